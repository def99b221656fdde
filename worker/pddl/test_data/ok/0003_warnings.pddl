; Legal, but every construct here earns a warning.
(define (domain odd)
  (:predicates (p ?x) (q) (r ?x ?y))
  (:action idle :parameters (?x))
  (:action noop :parameters () :precondition (q) :effect (and))
  (:action shadow
    :parameters (?x ?unused)
    :precondition (and (not (q)) (exists (?x) (p ?x)) (= ?x ?x))
    :effect (when (p ?x) (q))))
(define (problem odd-1)
  (:domain odd)
  (:objects a b)
  (:init (p a) (p a) (not (q)))
  (:goal (forall (?y) (p ?y))))
