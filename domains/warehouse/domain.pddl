; A warehouse robot that must reach the dock from its bay.
;
; With its visible action (move along roads) it cannot: the short way is a low
; aisle it can only crawl through, the long way a heavy door it can only push
; through.  Both are hidden actions, each behind an empowering action that
; switches on the hardware it needs.  A wet patch on the long way makes the
; robot skid back when it moves off it.
;
; The ";@" lines are afplan declarations; every other PDDL tool ignores them.

;@ (:visible move)
;@ (:hidden (crawl :cost 3) (push-through :cost 2))
;@ (:empowering (lower-chassis :makes-visible (crawl))
;@              (extend-arm :makes-visible (push-through)))
;@ (:hazard skid
;@   :parameters (?from ?to ?back - place)
;@   :triggers (move)
;@   :source (and (at ?from) (wet ?from) (road ?back ?from))
;@   :effect (and (not (at ?from)) (at ?back))
;@   :class slippery)

(define (domain warehouse)
  (:requirements :strips :typing)
  (:types place)
  (:predicates
    (at ?p - place)
    (road ?from ?to - place)
    (aisle ?from ?to - place)
    (door ?from ?to - place)
    (wet ?p - place)
    (chassis-low)
    (arm-extended))

  (:action move
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (road ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))

  (:action crawl
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (aisle ?from ?to) (chassis-low))
    :effect (and (not (at ?from)) (at ?to)))

  (:action push-through
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (door ?from ?to) (arm-extended))
    :effect (and (not (at ?from)) (at ?to)))

  (:action lower-chassis
    :parameters ()
    :precondition (and)
    :effect (chassis-low))

  (:action extend-arm
    :parameters ()
    :precondition (and)
    :effect (arm-extended)))
