; Cooking preparation II: twelve items from the fridge, the cabinet and the shelf to the
; counter; both doors closed again.
(define (problem cooking-prep-2)
  (:domain household)
  (:objects milk eggs butter cheese juice flour sugar rice salt bread bowl apple - item
            fridge cabinet - container shelf counter - surface)
  (:init (hand-empty) (has-door fridge) (has-door cabinet)
         (in milk fridge) (in eggs fridge) (in butter fridge) (in cheese fridge) (in juice fridge)
         (in flour cabinet) (in sugar cabinet) (in rice cabinet) (in salt cabinet)
         (in bread shelf) (in bowl shelf) (in apple shelf))
  (:goal (and (in milk counter) (in eggs counter) (in butter counter) (in cheese counter) (in juice counter)
              (in flour counter) (in sugar counter) (in rice counter) (in salt counter)
              (in bread counter) (in bowl counter) (in apple counter)
              (was-opened fridge) (not (door-open fridge)) (was-opened cabinet) (not (door-open cabinet)))))
