(define (domain robot)
  (:requirements :strips :typing)
  (:types room item - object)
  (:predicates (at-robot ?r - room) (at ?i - item ?r - room)
               (holding ?i - item) (handempty) (connected ?a ?b - room))
  (:action move
    :parameters (?from - room ?to - object)
    :precondition (and (at-robot ?from) (connected ?from ?to))
    :effect (and (at-robot ?to) (not (at-robot ?from))))
  (:action pick
    :parameters (?i - item ?r - room)
    :precondition (and (at-robot ?r) (at ?i ?r) (handempty))
    :effect (and (holding ?i) (not (at ?i ?r)) (not (handempty))))
  (:action drop
    :parameters (?i - item ?r - room)
    :precondition (and (at-robot ?i) (holding ?i))
    :effect (and (at ?i ?r) (handempty) (not (holding ?i)))))
