; The goal holds initially: the empty plan.
(define (problem switches-trivial)
  (:domain switches)
  (:objects s1 s2)
  (:init (on s1))
  (:goal (or (on s1) (on s2))))
