; A mine-rescue robot on a graph of tunnel sections.  Shape: an OPPORTUNISTIC
; GAIN.  Driving towards an unstable section brings the roof down: rubble fills
; that section (the visible `drive` cannot enter rubble), and the falling rock
; knocks the guard off the robot's tracks, which makes the hidden `track-drive`
; visible -- no empowering action needed.  Antifragile because: the gain
; itself (visible-track-drive, set by the rockfall) lets it climb the rubble; the
; empowering `fit-tracks` (at the workshop) makes `track-drive` visible too, so
; the design does not rely on luck.
;@ (:visible drive)
;@ (:hidden (track-drive :cost 2))
;@ (:empowering (fit-tracks :makes-visible (track-drive)))
;@ (:hazard rockfall
;@   :parameters (?from ?to - section)
;@   :triggers ((drive ?from ?to))
;@   :source (and (at ?from) (tunnel ?from ?to) (unstable ?to) (not (rubble ?to)))
;@   :effect (and (rubble ?to) (visible-track-drive))
;@   :class roof-fall)

(define (domain mine-rockfall)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types section)
  (:predicates (at ?s - section) (tunnel ?a ?b - section) (unstable ?s - section)
               (rubble ?s - section) (workshop ?s - section) (tracks-fitted))
  (:functions (total-cost) - number)

  (:action drive
    :parameters (?from ?to - section)
    :precondition (and (at ?from) (tunnel ?from ?to) (not (rubble ?to)))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action track-drive
    :parameters (?from ?to - section)
    :precondition (and (at ?from) (tunnel ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action fit-tracks
    :parameters (?s - section)
    :precondition (and (at ?s) (workshop ?s) (not (tracks-fitted)))
    :effect (and (tracks-fitted) (increase (total-cost) 1))))
