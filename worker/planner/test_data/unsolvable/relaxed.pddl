; The key lies behind the door it opens: the goal is unreachable even ignoring deletes.
(define (problem doors-relaxed)
  (:domain doors)
  (:objects hall vault - room k - key)
  (:init (at hall) (needs hall vault k))
  (:goal (at vault)))
