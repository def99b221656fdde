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
