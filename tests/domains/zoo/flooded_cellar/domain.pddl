; A maintenance robot in a cellar, on a graph of rooms.  Shape: an UNRESTRICTED
; hazard (no :triggers): in the low rooms the water rises now and then, after
; any step the robot takes there (reading a meter included), and washes it down
; the channel into the sump, a pit the robot cannot drive out of.  The meters
; to read are in the low rooms, so no plan avoids the water (nothing makes the
; system robust).  Antifragile because: the hidden `climb-ladder` (made visible
; by the empowering `extend-grapple`) climbs out of the sump back to the hall,
; which makes it resilient.
;@ (:visible move read-meter)
;@ (:hidden (climb-ladder :cost 2))
;@ (:empowering (extend-grapple :makes-visible (climb-ladder)))
;@ (:hazard rising-water
;@   :parameters (?r ?pit - room)
;@   :source (and (at ?r) (low ?r) (channel ?r ?pit))
;@   :effect (and (not (at ?r)) (at ?pit))
;@   :class flood)

(define (domain flooded-cellar)
  (:requirements :strips :typing :negative-preconditions)
  (:types room)
  (:predicates (at ?r - room) (door ?a ?b - room) (ladder ?a ?b - room)
               (low ?r - room) (channel ?r ?pit - room)
               (meter ?r - room) (read ?r - room) (grapple-out))

  (:action move
    :parameters (?from ?to - room)
    :precondition (and (at ?from) (door ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))

  (:action read-meter
    :parameters (?r - room)
    :precondition (and (at ?r) (meter ?r))
    :effect (read ?r))

  (:action climb-ladder
    :parameters (?from ?to - room)
    :precondition (and (at ?from) (ladder ?from ?to) (grapple-out))
    :effect (and (not (at ?from)) (at ?to)))

  (:action extend-grapple
    :parameters ()
    :precondition (not (grapple-out))
    :effect (grapple-out)))
