; r1 - r2 - r3, and r2 - r4 where the alarm is: visit r3 without opening d24, then close d12.
(define (problem doors-1)
  (:domain doors)
  (:objects r1 r2 r3 r4 - room d12 d23 d24 - door)
  (:init (at r1) (alarm r4)
         (joins d12 r1 r2) (joins d12 r2 r1) (joins d23 r2 r3) (joins d23 r3 r2)
         (joins d24 r2 r4) (joins d24 r4 r2))
  (:goal (and (done r3) (not (open d12)))))
