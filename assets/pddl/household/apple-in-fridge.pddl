; Extra task: the apple from the shelf into the fridge; the fridge closed again.
(define (problem apple-in-fridge)
  (:domain household)
  (:objects apple - item fridge - container shelf - surface)
  (:init (hand-empty) (has-door fridge) (in apple shelf))
  (:goal (and (in apple fridge) (was-opened fridge) (not (door-open fridge)))))
