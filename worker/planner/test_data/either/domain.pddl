; `either` types, which Fast Downward rejects and pddl-art accepts.
(define (domain carry)
  (:requirements :typing)
  (:types box crate place)
  (:predicates (at ?x - (either box crate) ?p - place) (holding ?x - (either box crate)) (empty))
  (:action take
    :parameters (?x - (either box crate) ?p - place)
    :precondition (and (at ?x ?p) (empty))
    :effect (and (holding ?x) (not (at ?x ?p)) (not (empty))))
  (:action put
    :parameters (?x - (either box crate) ?p - place)
    :precondition (holding ?x)
    :effect (and (at ?x ?p) (empty) (not (holding ?x)))))
