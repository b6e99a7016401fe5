; The kitchen robot of issue 20, all at once: on a graph of tiles, with a
; gripper that greases (a state hazard that holds everywhere), customers who
; bump the carried cup onto the floor (an object dropped), and a wet tile that
; makes it slip and fall (a positional hazard).  Shapes combined: 1, 2, 3.
; Antifragile because: the visible `wipe-gripper` (at the sink) clears the
; grease; the hidden `carry-high` (made visible by `raise-tray`) walks through
; the customers without being bumped; the hidden `pick-from-floor` (made
; visible by `extend-reach`) recovers a dropped item; the hidden `stand-up`
; (made visible by `unfold-arms`) gets a fallen robot up.
;@ (:visible move grasp place wipe-gripper)
;@ (:hidden (carry-high :cost 2) (pick-from-floor :cost 2) (stand-up :cost 1))
;@ (:empowering (raise-tray :makes-visible (carry-high))
;@              (extend-reach :makes-visible (pick-from-floor))
;@              (unfold-arms :makes-visible (stand-up)))
;@ (:hazard grease-up
;@   :parameters (?i - item ?t - tile)
;@   :triggers ((grasp ?i ?t))
;@   :source (and (at ?t) (on ?i ?t) (hand-empty) (oily ?i) (not (greasy)))
;@   :effect (and (not (on ?i ?t)) (not (hand-empty)) (holding ?i) (greasy))
;@   :class grease)
;@ (:hazard fumble
;@   :parameters (?i - item ?t - tile)
;@   :triggers ((grasp ?i ?t))
;@   :source (and (at ?t) (on ?i ?t) (hand-empty) (greasy))
;@   :effect (and (not (on ?i ?t)) (on-floor ?i ?t))
;@   :class dropped)
;@ (:hazard customer-bump
;@   :parameters (?from ?to - tile ?i - item)
;@   :triggers ((move ?from ?to))
;@   :source (and (at ?from) (link ?from ?to) (crowded ?to) (holding ?i))
;@   :effect (and (not (at ?from)) (at ?to) (not (holding ?i)) (hand-empty) (on-floor ?i ?to))
;@   :class dropped)
;@ (:hazard slip
;@   :parameters (?t - tile)
;@   :triggers (move carry-high)
;@   :source (and (at ?t) (wet ?t) (not (fallen)))
;@   :effect (fallen)
;@   :class slippery)

(define (domain kitchen-robot)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types tile item)
  (:predicates (at ?t - tile) (link ?a ?b - tile) (on ?i - item ?t - tile)
               (on-floor ?i - item ?t - tile) (holding ?i - item) (hand-empty)
               (greasy) (oily ?i - item) (sink ?t - tile) (crowded ?t - tile)
               (wet ?t - tile) (fallen) (tray-up) (reach-out) (arms-out))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to) (not (fallen)))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action carry-high
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to) (not (fallen)) (tray-up))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 2)))

  (:action grasp
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on ?i ?t) (hand-empty) (not (fallen)))
    :effect (and (not (on ?i ?t)) (not (hand-empty)) (holding ?i) (increase (total-cost) 1)))

  (:action pick-from-floor
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on-floor ?i ?t) (hand-empty) (reach-out) (not (fallen)))
    :effect (and (not (on-floor ?i ?t)) (not (hand-empty)) (holding ?i) (increase (total-cost) 2)))

  (:action place
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (holding ?i) (not (fallen)))
    :effect (and (not (holding ?i)) (hand-empty) (on ?i ?t) (increase (total-cost) 1)))

  (:action wipe-gripper
    :parameters (?t - tile)
    :precondition (and (at ?t) (sink ?t) (greasy))
    :effect (and (not (greasy)) (increase (total-cost) 1)))

  (:action stand-up
    :parameters ()
    :precondition (and (fallen) (arms-out))
    :effect (and (not (fallen)) (increase (total-cost) 1)))

  (:action raise-tray :parameters () :precondition (not (tray-up))
    :effect (and (tray-up) (increase (total-cost) 1)))
  (:action extend-reach :parameters () :precondition (not (reach-out))
    :effect (and (reach-out) (increase (total-cost) 1)))
  (:action unfold-arms :parameters () :precondition (not (arms-out))
    :effect (and (arms-out) (increase (total-cost) 1))))
