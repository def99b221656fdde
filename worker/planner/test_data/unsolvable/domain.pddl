; Keys and doors (written for pddl-art).
(define (domain doors)
  (:requirements :strips :typing)
  (:types room key)
  (:predicates (at ?r - room) (link ?a ?b - room) (needs ?a ?b - room ?k - key) (has ?k - key) (lies ?k - key ?r - room))
  (:action walk
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (link ?a ?b))
    :effect (and (at ?b) (not (at ?a))))
  (:action unlock-walk
    :parameters (?a ?b - room ?k - key)
    :precondition (and (at ?a) (needs ?a ?b ?k) (has ?k))
    :effect (and (at ?b) (not (at ?a))))
  (:action take
    :parameters (?k - key ?r - room)
    :precondition (and (at ?r) (lies ?k ?r))
    :effect (and (has ?k) (not (lies ?k ?r)))))
