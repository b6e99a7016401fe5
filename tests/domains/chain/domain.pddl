; A chain of three cells, c0 -> c1 -> c2, for the designs that act by a policy: small
; enough to work out their values by hand (tests/agent/test_policy_designs.py).
;
; Walking on from a slippery cell slips back home (with the scenario's hazard
; probability); the hidden jump goes from c0 straight to c2 at cost 5.  Variants of the
; problem make the chain crumble (a fall is a dead end) or dent the walker (a second
; bump breaks it), a rough cell trips it up where it stands and a gust may blow it back
; off the goal (each with a :probability of its own).
;@ (:visible walk)
;@ (:hidden (jump :cost 1))
;@ (:hazard slip
;@   :parameters (?a ?h - cell)
;@   :triggers (walk)
;@   :source (and (at ?a) (slippery ?a) (home ?h))
;@   :effect (and (not (at ?a)) (at ?h))
;@   :class slippery)
;@ (:hazard fall
;@   :parameters (?a - cell)
;@   :triggers (walk)
;@   :source (and (at ?a) (crumbling ?a))
;@   :effect (and (not (at ?a)) (fallen)))
;@ (:hazard dent
;@   :parameters (?a - cell)
;@   :triggers (walk)
;@   :source (and (at ?a) (bumpy ?a) (not (dented)))
;@   :effect (dented))
;@ (:hazard break
;@   :parameters (?a - cell)
;@   :triggers (walk)
;@   :source (and (at ?a) (bumpy ?a) (dented))
;@   :effect (and (not (at ?a)) (fallen)))
;@ (:hazard trip
;@   :parameters (?a - cell)
;@   :triggers (walk)
;@   :source (and (at ?a) (rough ?a))
;@   :effect (and)
;@   :probability 0.3)
;@ (:hazard gust
;@   :parameters (?a ?b - cell)
;@   :source (and (at ?a) (windy ?a) (back ?a ?b))
;@   :effect (and (not (at ?a)) (at ?b))
;@   :probability 0.25)

(define (domain chain)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types cell)
  (:predicates (at ?c - cell) (link ?a ?b - cell) (far ?a ?b - cell) (home ?c - cell)
               (slippery ?c - cell) (crumbling ?c - cell) (bumpy ?c - cell) (windy ?c - cell)
               (rough ?c - cell)
               (back ?a ?b - cell) (dented) (fallen))
  (:functions (total-cost) - number)
  (:action walk
    :parameters (?a ?b - cell)
    :precondition (and (at ?a) (link ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 1)))
  (:action jump
    :parameters (?a ?b - cell)
    :precondition (and (at ?a) (far ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 5))))
