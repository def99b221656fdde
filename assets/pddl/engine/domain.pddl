; Reference domain for the engine-maintenance tasks (check oil, oil cap, oil filter, oil
; change). The gripper is implicit: `(at ?x)` says where it is. Memory predicates
; (`inspected`, `was-on`, `poured`) record what happened, for goals whose start and end
; look the same.
(define (domain engine)
  (:requirements :adl)
  (:types part place - object
          dipstick threaded container - part
          tube mount surface area - place)
  (:predicates
    (at ?x - object)
    (holding ?p - part)
    (hand-empty)
    (mounted ?p - part)
    (in-tube ?d - dipstick ?t - tube)
    (tube-free ?t - tube)
    (fastened ?p - threaded ?m - mount)
    (mount-free ?m - mount)
    (fits ?p - part ?m - place)
    (oil-port ?m - mount)
    (has-oil ?c - container)
    (on ?p - part ?s - surface)
    (was-on ?p - part ?s - surface)
    (inspected ?d - dipstick)
    (poured ?c - container)
    (oil-full))
  (:action move_to
    :parameters (?x - object)
    :precondition (and (not (at ?x))
                       (not (exists (?p - part) (and (holding ?p) (mounted ?p)))))
    :effect (and (at ?x)
                 (forall (?y - object) (when (not (= ?y ?x)) (not (at ?y))))))
  (:action grasp
    :parameters (?p - part)
    :precondition (and (at ?p) (hand-empty))
    :effect (and (holding ?p) (not (hand-empty))))
  (:action release
    :parameters (?p - part)
    :precondition (holding ?p)
    :effect (and (hand-empty) (not (holding ?p)) (forall (?y - object) (not (at ?y)))))
  (:action place
    :parameters (?p - part ?s - surface)
    :precondition (and (holding ?p) (not (mounted ?p)))
    :effect (and (on ?p ?s) (was-on ?p ?s) (hand-empty) (not (holding ?p)) (at ?p)
                 (forall (?y - object) (when (not (= ?y ?p)) (not (at ?y))))))
  (:action pull_out
    :parameters (?d - dipstick)
    :precondition (and (holding ?d) (mounted ?d))
    :effect (and (not (mounted ?d))
                 (forall (?t - tube) (when (in-tube ?d ?t) (and (not (in-tube ?d ?t)) (tube-free ?t))))))
  (:action insert
    :parameters (?d - dipstick ?t - tube)
    :precondition (and (holding ?d) (not (mounted ?d)) (tube-free ?t) (fits ?d ?t))
    :effect (and (in-tube ?d ?t) (mounted ?d) (not (tube-free ?t))))
  (:action inspect
    :parameters (?d - dipstick)
    :precondition (and (holding ?d) (not (mounted ?d)))
    :effect (inspected ?d))
  (:action unscrew
    :parameters (?p - threaded)
    :precondition (and (holding ?p) (mounted ?p))
    :effect (and (not (mounted ?p))
                 (forall (?m - mount) (when (fastened ?p ?m) (and (not (fastened ?p ?m)) (mount-free ?m))))))
  (:action screw
    :parameters (?p - threaded ?m - mount)
    :precondition (and (holding ?p) (not (mounted ?p)) (mount-free ?m) (fits ?p ?m))
    :effect (and (fastened ?p ?m) (mounted ?p) (not (mount-free ?m))
                 (forall (?s - surface) (not (on ?p ?s)))))
  (:action pour
    :parameters (?c - container ?m - mount)
    :precondition (and (holding ?c) (oil-port ?m) (mount-free ?m) (has-oil ?c))
    :effect (and (oil-full) (poured ?c) (forall (?y - object) (not (at ?y))))))
