; A sample-return rover with soft sand AND dust storms, on a graph of sites.
; Shapes combined: a hazard bound to its trigger's arguments (sinking when it
; drives INTO soft sand, `(stuck)`), and an unrestricted one (a dust storm on
; the open plains, after any step there, covers the solar panels: `drive` needs
; `(panels-clean)`), which the scenario switches on from mission 3.
; Antifragile because: the hidden `dig-out` (made visible by `unstow-shovel`)
; frees a stuck rover, the hidden `crawl-drive` (made visible by
; `lower-tyre-pressure`) never sinks, and the hidden `shake-panels` (made
; visible by `unlock-actuators`) clears the dust.
;@ (:visible drive collect)
;@ (:hidden (dig-out :cost 1) (crawl-drive :cost 2) (shake-panels :cost 1))
;@ (:empowering (unstow-shovel :makes-visible (dig-out))
;@              (lower-tyre-pressure :makes-visible (crawl-drive))
;@              (unlock-actuators :makes-visible (shake-panels)))
;@ (:hazard sink
;@   :parameters (?from ?to - site)
;@   :triggers ((drive ?from ?to))
;@   :source (and (at ?from) (road ?from ?to) (soft ?to) (not (stuck)))
;@   :effect (and (not (at ?from)) (at ?to) (stuck))
;@   :class soft-ground)
;@ (:hazard dust-storm
;@   :parameters (?s - site)
;@   :source (and (at ?s) (open-plain ?s) (panels-clean))
;@   :effect (not (panels-clean))
;@   :class dust)

(define (domain rover-storms)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types site)
  (:predicates (at ?s - site) (road ?a ?b - site) (soft ?s - site) (stuck)
               (open-plain ?s - site) (panels-clean)
               (sample-site ?s - site) (have-sample ?s - site)
               (shovel-out) (tyres-low) (actuators-free))
  (:functions (total-cost) - number)

  (:action drive
    :parameters (?from ?to - site)
    :precondition (and (at ?from) (road ?from ?to) (not (stuck)) (panels-clean))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action crawl-drive
    :parameters (?from ?to - site)
    :precondition (and (at ?from) (road ?from ?to) (not (stuck)) (panels-clean) (tyres-low))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action dig-out
    :parameters ()
    :precondition (and (stuck) (shovel-out))
    :effect (and (not (stuck)) (increase (total-cost) 2)))

  (:action shake-panels
    :parameters ()
    :precondition (and (not (panels-clean)) (actuators-free))
    :effect (and (panels-clean) (increase (total-cost) 1)))

  (:action collect
    :parameters (?s - site)
    :precondition (and (at ?s) (sample-site ?s) (not (stuck)))
    :effect (and (have-sample ?s) (increase (total-cost) 1)))

  (:action unstow-shovel :parameters () :precondition (not (shovel-out))
    :effect (and (shovel-out) (increase (total-cost) 1)))
  (:action lower-tyre-pressure :parameters () :precondition (not (tyres-low))
    :effect (and (tyres-low) (increase (total-cost) 1)))
  (:action unlock-actuators :parameters () :precondition (not (actuators-free))
    :effect (and (actuators-free) (increase (total-cost) 1))))
