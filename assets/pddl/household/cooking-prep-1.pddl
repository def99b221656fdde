; Cooking preparation I: five items from the fridge, the cabinet and the shelf to the
; counter; both doors closed again.
(define (problem cooking-prep-1)
  (:domain household)
  (:objects milk eggs flour sugar bread - item fridge cabinet - container shelf counter - surface)
  (:init (hand-empty) (has-door fridge) (has-door cabinet)
         (in milk fridge) (in eggs fridge) (in flour cabinet) (in sugar cabinet) (in bread shelf))
  (:goal (and (in milk counter) (in eggs counter) (in flour counter) (in sugar counter) (in bread counter)
              (was-opened fridge) (not (door-open fridge)) (was-opened cabinet) (not (door-open cabinet)))))
