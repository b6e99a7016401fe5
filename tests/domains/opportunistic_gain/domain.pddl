; A robot crossing a crumbling ledge: leaving the ledge, it may fall into the pit
; below; the fall jolts its climbing gear loose and makes climb visible (an
; opportunistic gain: no empowering action sets visible-climb), and from the pit
; it climbs the ladder to the goal.  Climb is hidden otherwise.
;@ (:visible move)
;@ (:hidden (climb :cost 2))
;@ (:hazard crumble :parameters (?p ?q - place) :triggers (move)
;@   :source (and (at ?p) (crumbling ?p) (below ?p ?q))
;@   :effect (and (not (at ?p)) (at ?q) (visible-climb))
;@   :class fall)
(define (domain opportunistic-gain)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (ladder ?a ?b - place)
               (crumbling ?p - place) (below ?p ?q - place))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action climb :parameters (?a ?b - place)
    :precondition (and (at ?a) (ladder ?a ?b)) :effect (and (not (at ?a)) (at ?b))))
