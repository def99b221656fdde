; Bring milk from the fridge and flour from the cabinet to the counter, and leave both
; doors closed.
(define (problem cooking-prep)
  (:domain kitchen)
  (:objects fridge cabinet - container counter - surface start - place milk flour - item)
  (:init (at-robot start) (hand-empty)
         (has-door fridge) (has-door cabinet)
         (in milk fridge) (in flour cabinet))
  (:goal (and (in milk counter) (in flour counter)
              (was-opened fridge) (not (open fridge))
              (was-opened cabinet) (not (open cabinet)))))
