; A lift that serves passengers with conditional and universal effects, and a maintenance
; check with quantified, disjunctive and negative preconditions (written for pddl-art).
(define (domain lift)
  (:requirements :adl)
  (:types passenger floor)
  (:constants ground - floor)
  (:predicates (origin ?p - passenger ?f - floor) (destin ?p - passenger ?f - floor)
               (above ?a ?b - floor) (boarded ?p - passenger) (served ?p - passenger)
               (lift-at ?f - floor) (inspected ?f - floor) (broken ?f - floor))
  (:action stop
    :parameters (?f - floor)
    :precondition (lift-at ?f)
    :effect (and
      (forall (?p - passenger)
        (when (and (boarded ?p) (destin ?p ?f))
              (and (not (boarded ?p)) (served ?p))))
      (forall (?p - passenger)
        (when (and (origin ?p ?f) (not (served ?p)))
              (boarded ?p)))))
  (:action up
    :parameters (?a ?b - floor)
    :precondition (and (lift-at ?a) (above ?a ?b) (not (broken ?b)))
    :effect (and (lift-at ?b) (not (lift-at ?a))))
  (:action down
    :parameters (?a ?b - floor)
    :precondition (and (lift-at ?a) (above ?b ?a) (not (= ?a ?b)))
    :effect (and (lift-at ?b) (not (lift-at ?a))))
  (:action inspect
    :parameters (?f - floor)
    :precondition (and (lift-at ?f)
                       (or (= ?f ground) (exists (?g - floor) (and (above ?g ?f) (inspected ?g))))
                       (forall (?p - passenger) (imply (origin ?p ?f) (served ?p))))
    :effect (inspected ?f)))

(define (problem lift-3)
  (:domain lift)
  (:objects f1 f2 f3 - floor alice bob carol - passenger)
  (:init (lift-at ground)
         (above ground f1) (above ground f2) (above ground f3)
         (above f1 f2) (above f1 f3) (above f2 f3)
         (origin alice f1) (destin alice f3)
         (origin bob f3) (destin bob ground)
         (origin carol f2) (destin carol f1))
  (:goal (and (forall (?p - passenger) (served ?p)) (inspected f1))))
