; Extra task: change the oil filter and check the oil level.
(define (problem filter-and-oil)
  (:domain engine)
  (:objects old_filter new_filter - threaded filter_mount - mount side_table - surface
            dipstick - dipstick dipstick_tube - tube)
  (:init (hand-empty) (mounted old_filter) (fastened old_filter filter_mount)
         (on new_filter side_table) (fits old_filter filter_mount) (fits new_filter filter_mount)
         (mounted dipstick) (in-tube dipstick dipstick_tube) (fits dipstick dipstick_tube))
  (:goal (and (fastened new_filter filter_mount) (on old_filter side_table)
              (inspected dipstick) (in-tube dipstick dipstick_tube))))
