; The warehouse robot on a bumpy floor: a jolt there lowers its chassis and
; makes crawling visible -- an opportunistic gain, no empowering needed.
;@ (:visible move)
;@ (:hidden (crawl :cost 3) (push-through :cost 2))
;@ (:empowering (lower-chassis :makes-visible (crawl))
;@              (extend-arm :makes-visible (push-through)))
;@ (:hazard jolt
;@   :parameters (?p - place)
;@   :source (and (at ?p) (bumpy ?p) (not (chassis-low)))
;@   :effect (and (chassis-low) (visible-crawl))
;@   :class bump)

(define (domain jolt)
  (:requirements :strips :typing :negative-preconditions)
  (:types place)
  (:predicates (at ?p - place) (road ?from ?to - place) (aisle ?from ?to - place)
               (door ?from ?to - place) (bumpy ?p - place) (chassis-low) (arm-extended))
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
