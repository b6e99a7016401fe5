; A survey rover on a graph of waypoints (lander, plain, dunes, ridge, ...) that
; navigates by camera.  Shapes: a hazard that CLEARS A PREDICATE the agent reads,
; and an UNRESTRICTED hazard (no :triggers).  On exposed waypoints a dust storm
; can blow at any time, after any step: it coats the lens and clears
; `(camera-clean)`, which `navigate` requires.  Antifragile because: the hidden
; `clean-lens` (made visible by the empowering `unpack-brush`) wipes the lens,
; and the hidden `dead-reckon` (made visible by `calibrate-odometry`) drives on
; wheel odometry alone, with or without a clean camera.  No plan to the outcrop
; avoids the exposed ridge, so no unlock set makes the system robust; either one
; makes it resilient.
;@ (:visible navigate)
;@ (:hidden (clean-lens :cost 1) (dead-reckon :cost 3))
;@ (:empowering (unpack-brush :makes-visible (clean-lens))
;@              (calibrate-odometry :makes-visible (dead-reckon)))
;@ (:hazard dust-storm
;@   :parameters (?p - waypoint)
;@   :source (and (at ?p) (exposed ?p) (camera-clean))
;@   :effect (not (camera-clean))
;@   :class dust)

(define (domain dusty-lens)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types waypoint)
  (:predicates (at ?p - waypoint) (link ?a ?b - waypoint) (exposed ?p - waypoint)
               (camera-clean) (brush-ready) (odometry-calibrated))
  (:functions (total-cost) - number)

  (:action navigate
    :parameters (?from ?to - waypoint)
    :precondition (and (at ?from) (link ?from ?to) (camera-clean))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action dead-reckon
    :parameters (?from ?to - waypoint)
    :precondition (and (at ?from) (link ?from ?to) (odometry-calibrated))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action clean-lens
    :parameters ()
    :precondition (and (brush-ready) (not (camera-clean)))
    :effect (and (camera-clean) (increase (total-cost) 1)))

  (:action unpack-brush
    :parameters ()
    :precondition (not (brush-ready))
    :effect (and (brush-ready) (increase (total-cost) 1)))

  (:action calibrate-odometry
    :parameters ()
    :precondition (not (odometry-calibrated))
    :effect (and (odometry-calibrated) (increase (total-cost) 1))))
