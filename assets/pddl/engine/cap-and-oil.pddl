; Extra task: check the oil level, and open the oil cap and close it again.
(define (problem cap-and-oil)
  (:domain engine)
  (:objects dipstick - dipstick dipstick_tube - tube cap - threaded oil_port - mount side_table - surface)
  (:init (hand-empty) (mounted dipstick) (in-tube dipstick dipstick_tube) (fits dipstick dipstick_tube)
         (mounted cap) (fastened cap oil_port) (fits cap oil_port) (oil-port oil_port))
  (:goal (and (inspected dipstick) (in-tube dipstick dipstick_tube)
              (fastened cap oil_port) (was-on cap side_table))))
