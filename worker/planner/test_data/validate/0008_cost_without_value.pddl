; Driving on roads of different lengths with action costs (written for pddl-art).
(define (domain roads)
  (:requirements :typing :action-costs)
  (:types city truck)
  (:predicates (at ?t - truck ?c - city) (road ?a ?b - city) (visited ?c - city))
  (:functions (total-cost) - number (length ?a ?b - city) - number)
  (:action drive
    :parameters (?t - truck ?a ?b - city)
    :precondition (and (at ?t ?a) (road ?a ?b))
    :effect (and (not (at ?t ?a)) (at ?t ?b) (visited ?b)
                 (increase (total-cost) (length ?a ?b)))))

; The direct road a-d costs 10; the detour a-b-c-d costs 6 in three steps.
(define (problem roads-1)
  (:domain roads)
  (:objects a b c d - city t - truck)
  (:init (at t a) (= (total-cost) 0)
         (road a d) (= (length a d) 10)
         (road a b) (= (length a b) 2)
         (road b c)
         (road c d) (= (length c d) 2))
  (:goal (at t d))
  (:metric minimize (total-cost)))
