; Doors between rooms: what the robot can reach, and whether the alarm stays quiet, are
; derived predicates (recursive, and one with negation over another).
(define (domain doors)
  (:requirements :strips :typing :derived-predicates :negative-preconditions
                 :existential-preconditions)
  (:types room door)
  (:predicates (at ?r - room) (joins ?d - door ?a ?b - room) (open ?d - door)
               (alarm ?r - room) (done ?r - room) (reach ?r - room) (quiet))
  (:derived (reach ?r - room) (at ?r))
  (:derived (reach ?b - room)
    (exists (?a - room ?d - door) (and (reach ?a) (joins ?d ?a ?b) (open ?d))))
  (:derived (quiet) (not (exists (?r - room) (and (alarm ?r) (reach ?r)))))
  (:action open
    :parameters (?d - door ?a ?b - room)
    :precondition (and (reach ?a) (joins ?d ?a ?b) (not (open ?d)))
    :effect (open ?d))
  (:action close
    :parameters (?d - door)
    :precondition (open ?d)
    :effect (not (open ?d)))
  (:action visit
    :parameters (?r - room)
    :precondition (and (reach ?r) (quiet))
    :effect (done ?r)))
