(DEFINE(DOMAIN Robot)(:REQUIREMENTS :STRIPS)(:PREDICATES(At ?X)(Clear))(:ACTION Go :PARAMETERS(?x):PRECONDITION(AND(clear)(at ?X)):EFFECT(NOT(At ?x))))
(define(problem P)(:domain ROBOT)(:objects A)(:init(AT a)(CLEAR))(:goal(not(at A))))
