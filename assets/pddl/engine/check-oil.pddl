; Check the oil level: pull the dipstick out, inspect it, put it back.
(define (problem check-oil)
  (:domain engine)
  (:objects dipstick - dipstick dipstick_tube - tube)
  (:init (hand-empty) (mounted dipstick) (in-tube dipstick dipstick_tube) (fits dipstick dipstick_tube))
  (:goal (and (inspected dipstick) (in-tube dipstick dipstick_tube))))
