; Walking to the key room is one-way, and the vault door is back in the hall: reachable
; ignoring deletes (the robot "stays" in the hall), but not really.
(define (problem doors-exhausted)
  (:domain doors)
  (:objects hall closet vault - room k - key)
  (:init (at hall) (link hall closet) (lies k closet) (needs hall vault k))
  (:goal (at vault)))
