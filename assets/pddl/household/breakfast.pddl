; Extra task: the bowl from the shelf, the cheese and the milk from the fridge, onto the
; counter; the fridge closed again.
(define (problem breakfast)
  (:domain household)
  (:objects bowl cheese milk - item fridge - container shelf counter - surface)
  (:init (hand-empty) (has-door fridge) (in bowl shelf) (in cheese fridge) (in milk fridge))
  (:goal (and (in bowl counter) (in cheese counter) (in milk counter)
              (was-opened fridge) (not (door-open fridge)))))
