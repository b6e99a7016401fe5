; A hospital courier robot on a GRAPH of named places (lobby, corridor, ward,
; ...) joined by `link`; no coordinates.  Shape: positional hazards on a graph.
; Mopped floors are wet: moving off a wet place the robot may slip and fall over
; where it stands; fallen, it cannot move.  The ward is reached only through the
; corridor, which the cleaners mopped (the scenario's world; the agent does not
; know).  Antifragile because: the hidden `tiptoe` (made visible by the
; empowering `fit-grip-soles`) never slips, so it crosses wet places robustly,
; and the hidden `stand-up` (made visible by `unfold-arms`) gets a fallen robot
; back on its wheels, so a slip is survivable (resilient).
;@ (:visible move)
;@ (:hidden (tiptoe :cost 2) (stand-up :cost 1))
;@ (:empowering (fit-grip-soles :makes-visible (tiptoe))
;@              (unfold-arms :makes-visible (stand-up)))
;@ (:hazard slip
;@   :parameters (?p - place)
;@   :triggers (move)
;@   :source (and (at ?p) (wet ?p) (not (fallen)))
;@   :effect (fallen)
;@   :class slippery)

(define (domain hospital-courier)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types place)
  (:predicates (at ?p - place) (link ?a ?b - place) (wet ?p - place)
               (fallen) (grip-soles) (arms-out))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (link ?from ?to) (not (fallen)))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action tiptoe
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (link ?from ?to) (grip-soles) (not (fallen)))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action stand-up
    :parameters ()
    :precondition (and (fallen) (arms-out))
    :effect (and (not (fallen)) (increase (total-cost) 1)))

  (:action fit-grip-soles
    :parameters ()
    :precondition (not (grip-soles))
    :effect (and (grip-soles) (increase (total-cost) 1)))

  (:action unfold-arms
    :parameters ()
    :precondition (not (arms-out))
    :effect (and (arms-out) (increase (total-cost) 1))))
