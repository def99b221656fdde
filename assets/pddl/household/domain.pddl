; Reference domain for the cooking-preparation tasks: items inside a fridge and a cabinet
; with doors, and on an open shelf, brought to the counter. `was-opened` remembers a door
; was opened, so "closed again" differs from "never opened".
(define (domain household)
  (:requirements :adl)
  (:types item place - object
          container surface - place)
  (:predicates
    (at ?x - object)
    (holding ?i - item)
    (hand-empty)
    (in ?i - item ?p - place)
    (has-door ?p - place)
    (door-open ?p - place)
    (was-opened ?p - place))
  (:action move_to
    :parameters (?x - object)
    :precondition (and (not (at ?x))
                       (forall (?i - item ?c - container)
                         (imply (and (= ?i ?x) (in ?i ?c) (has-door ?c)) (door-open ?c))))
    :effect (and (at ?x)
                 (forall (?y - object) (when (not (= ?y ?x)) (not (at ?y))))))
  (:action grasp
    :parameters (?i - item)
    :precondition (and (at ?i) (hand-empty)
                       (forall (?c - container) (imply (and (in ?i ?c) (has-door ?c)) (door-open ?c))))
    :effect (and (holding ?i) (not (hand-empty))
                 (forall (?p - place) (not (in ?i ?p)))))
  (:action release
    :parameters (?i - item)
    :precondition (holding ?i)
    :effect (and (hand-empty) (not (holding ?i)) (forall (?y - object) (not (at ?y)))))
  (:action place
    :parameters (?i - item ?p - place)
    :precondition (and (holding ?i) (or (not (has-door ?p)) (door-open ?p)))
    :effect (and (in ?i ?p) (hand-empty) (not (holding ?i)) (at ?i)
                 (forall (?y - object) (when (not (= ?y ?i)) (not (at ?y))))))
  (:action open
    :parameters (?c - container)
    :precondition (and (at ?c) (hand-empty) (has-door ?c) (not (door-open ?c)))
    :effect (and (door-open ?c) (was-opened ?c)))
  (:action close
    :parameters (?c - container)
    :precondition (and (at ?c) (hand-empty) (door-open ?c))
    :effect (not (door-open ?c))))
