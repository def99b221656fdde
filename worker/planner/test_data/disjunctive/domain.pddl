; A disjunctive, negative goal over a small switch board (written for pddl-art).
(define (domain switches)
  (:requirements :strips :negative-preconditions :disjunctive-preconditions)
  (:predicates (on ?s) (locked ?s))
  (:action turn-on :parameters (?s) :precondition (and (not (on ?s)) (not (locked ?s))) :effect (on ?s))
  (:action turn-off :parameters (?s) :precondition (on ?s) :effect (not (on ?s))))
