; Change the oil filter: the old one off and onto the side table, the new one on.
(define (problem oil-filter)
  (:domain engine)
  (:objects old_filter new_filter - threaded filter_mount - mount side_table - surface)
  (:init (hand-empty) (mounted old_filter) (fastened old_filter filter_mount)
         (on new_filter side_table) (fits old_filter filter_mount) (fits new_filter filter_mount))
  (:goal (and (fastened new_filter filter_mount) (on old_filter side_table))))
