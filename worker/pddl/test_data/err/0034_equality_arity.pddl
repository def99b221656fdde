(define (domain eq)
  (:requirements :equality)
  (:predicates (p ?x))
  (:action a :parameters (?x ?y) :precondition (not (= ?x)) :effect (p ?x)))
