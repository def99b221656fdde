; Open and close the oil cap: unscrew it, put it on the side table, screw it back.
(define (problem oil-cap)
  (:domain engine)
  (:objects cap - threaded oil_port - mount side_table - surface)
  (:init (hand-empty) (mounted cap) (fastened cap oil_port) (fits cap oil_port) (oil-port oil_port))
  (:goal (and (fastened cap oil_port) (was-on cap side_table))))
