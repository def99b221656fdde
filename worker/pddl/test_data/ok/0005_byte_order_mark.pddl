; A UTF-8 byte-order mark at the start (as some editors write it) is not part of the text.
(define (domain marked)
  (:predicates (p))
  (:action a :parameters () :precondition (p) :effect (not (p))))
