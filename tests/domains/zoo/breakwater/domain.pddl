; PATHOLOGICAL on purpose: a lighthouse robot on a breakwater.  Waves break over
; the exposed pier now and then (an unrestricted hazard: after any step taken
; there) and wash the robot into the sea, where it cannot drive.  The hidden
; `swim` (its float collar is always fitted) would bring it back to the quay,
; but the only action that makes it visible, `inflate-floats`, needs a full air
; tank, and the compressor is broken: no action fills the tank.  So the visible
; system is fragile and no unlock set the agent can obtain helps (a designer
; granting `swim` would: antifragile by design, not in fact); the agent should
; say it needs external support, not claim success.
;@ (:visible move check-lamp)
;@ (:hidden (swim :cost 2))
;@ (:empowering (inflate-floats :makes-visible (swim)))
;@ (:hazard wave
;@   :parameters (?p ?sea - place)
;@   :source (and (at ?p) (exposed ?p) (washes-into ?p ?sea))
;@   :effect (and (not (at ?p)) (at ?sea))
;@   :class swell)

(define (domain breakwater)
  (:requirements :strips :typing :negative-preconditions)
  (:types place)
  (:predicates (at ?p - place) (walkway ?a ?b - place) (shore ?sea ?land - place)
               (exposed ?p - place) (washes-into ?p ?sea - place)
               (lamp ?p - place) (lamp-checked ?p - place)
               (air-tank-full) (floats-on))

  (:action move
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (walkway ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))

  (:action check-lamp
    :parameters (?p - place)
    :precondition (and (at ?p) (lamp ?p))
    :effect (lamp-checked ?p))

  (:action swim
    :parameters (?sea ?land - place)
    :precondition (and (at ?sea) (shore ?sea ?land))
    :effect (and (not (at ?sea)) (at ?land)))

  (:action inflate-floats
    :parameters ()
    :precondition (and (air-tank-full) (not (floats-on)))
    :effect (floats-on)))
