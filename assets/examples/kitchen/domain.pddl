; A kitchen robot fetching items from containers (the bundled example of pddl-art).
; Doors must be opened before items inside can be taken, and closed again afterwards:
; `was-opened` remembers that a door was opened, so "closed again" differs from
; "never opened" although both look the same.
(define (domain kitchen)
  (:requirements :strips :typing :negative-preconditions)
  (:types place item - object container surface - place)
  (:predicates
    (at-robot ?p - place)
    (in ?i - item ?p - place)
    (holding ?i - item)
    (hand-empty)
    (has-door ?c - container)
    (open ?c - container)
    (was-opened ?c - container))
  (:action move-to
    :parameters (?from ?to - place)
    :precondition (and (at-robot ?from) (not (at-robot ?to)))
    :effect (and (at-robot ?to) (not (at-robot ?from))))
  (:action open-door
    :parameters (?c - container)
    :precondition (and (at-robot ?c) (has-door ?c) (not (open ?c)) (hand-empty))
    :effect (and (open ?c) (was-opened ?c)))
  (:action close-door
    :parameters (?c - container)
    :precondition (and (at-robot ?c) (open ?c) (hand-empty))
    :effect (not (open ?c)))
  (:action pick-from-container
    :parameters (?i - item ?c - container)
    :precondition (and (at-robot ?c) (in ?i ?c) (open ?c) (hand-empty))
    :effect (and (holding ?i) (not (in ?i ?c)) (not (hand-empty))))
  (:action pick-from-surface
    :parameters (?i - item ?p - surface)
    :precondition (and (at-robot ?p) (in ?i ?p) (hand-empty))
    :effect (and (holding ?i) (not (in ?i ?p)) (not (hand-empty))))
  (:action place
    :parameters (?i - item ?p - place)
    :precondition (and (at-robot ?p) (holding ?i))
    :effect (and (in ?i ?p) (hand-empty) (not (holding ?i)))))
