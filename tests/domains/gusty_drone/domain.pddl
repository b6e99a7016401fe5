; A delivery drone on a grid, written for afplan's tests from the README alone.
; Gusts in some cells push the drone back one cell (west) when it flies out of
; them; hovering and climbing out with the stabiliser deployed is not affected.
;@ (:visible fly)
;@ (:hidden (hover-climb :cost 3))
;@ (:empowering (deploy-stabiliser :makes-visible (hover-climb) :cost 2))
;@ (:hazard gust
;@   :parameters (?c ?b - cell)
;@   :triggers (fly)
;@   :source (and (at ?c) (gusty ?c) (west ?c ?b))
;@   :effect (and (not (at ?c)) (at ?b))
;@   :class windy)

(define (domain gusty-drone)
  (:requirements :strips :typing :negative-preconditions)
  (:types cell)
  (:predicates (at ?c - cell) (adj ?a ?b - cell) (west ?c ?b - cell) (gusty ?c - cell)
               (stabilised))
  (:action fly
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))
  (:action hover-climb
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (stabilised))
    :effect (and (not (at ?from)) (at ?to)))
  (:action deploy-stabiliser
    :parameters ()
    :precondition (not (stabilised))
    :effect (stabilised)))
