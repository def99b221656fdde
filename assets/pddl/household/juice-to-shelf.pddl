; Extra task: the juice from the fridge onto the shelf; the fridge closed again.
(define (problem juice-to-shelf)
  (:domain household)
  (:objects juice - item fridge - container shelf - surface)
  (:init (hand-empty) (has-door fridge) (in juice fridge))
  (:goal (and (in juice shelf) (was-opened fridge) (not (door-open fridge)))))
