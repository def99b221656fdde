; Change the oil: cap off, pour oil in, cap back on.
(define (problem oil-change)
  (:domain engine)
  (:objects cap - threaded oil_container - container oil_port - mount side_table - surface)
  (:init (hand-empty) (mounted cap) (fastened cap oil_port) (fits cap oil_port) (oil-port oil_port)
         (on oil_container side_table) (has-oil oil_container))
  (:goal (and (oil-full) (fastened cap oil_port))))
