; A cafe robot carrying cups between the bar and the tables, over a graph of
; floor tiles.  Shape: hazards that DROP or MOVE objects.  Customers crowd some
; tiles: walking into a crowded tile with a cup, the robot is bumped and the cup
; falls onto that tile's floor (`(holding ?c)` -> `(on-floor ?c ?t)`).  Walking
; up to the wobbly shelf knocks the item on it off, onto the bench below (a
; moved object, still pickable).  Antifragile because: the hidden `carry-high`
; (made visible by the empowering `raise-tray`) walks with the cup held high,
; out of the customers' way (robust), and the hidden `pick-from-floor` (made
; visible by `extend-reach`) recovers a dropped cup (resilient).
;@ (:visible move pick put)
;@ (:hidden (carry-high :cost 2) (pick-from-floor :cost 2))
;@ (:empowering (raise-tray :makes-visible (carry-high))
;@              (extend-reach :makes-visible (pick-from-floor)))
;@ (:hazard bump
;@   :parameters (?from ?to - tile ?c - item)
;@   :triggers ((move ?from ?to))
;@   :source (and (at ?from) (link ?from ?to) (crowded ?to) (holding ?c))
;@   :effect (and (not (at ?from)) (at ?to) (not (holding ?c)) (hand-empty) (on-floor ?c ?to))
;@   :class knocked)
;@ (:hazard knock-off-shelf
;@   :parameters (?from ?to ?below - tile ?i - item)
;@   :triggers ((move ?from ?to))
;@   :source (and (at ?from) (link ?from ?to) (wobbly ?to) (on ?i ?to) (falls-to ?to ?below))
;@   :effect (and (not (at ?from)) (at ?to) (not (on ?i ?to)) (on ?i ?below))
;@   :class knocked)

(define (domain cafe)
  (:requirements :strips :typing :action-costs)
  (:types tile item)
  (:predicates (at ?t - tile) (link ?a ?b - tile) (on ?i - item ?t - tile)
               (on-floor ?i - item ?t - tile) (holding ?i - item) (hand-empty)
               (crowded ?t - tile) (wobbly ?t - tile) (falls-to ?t ?u - tile)
               (tray-up) (reach-out))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action carry-high
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to) (tray-up))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 2)))

  (:action pick
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on ?i ?t) (hand-empty))
    :effect (and (not (on ?i ?t)) (not (hand-empty)) (holding ?i) (increase (total-cost) 1)))

  (:action pick-from-floor
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on-floor ?i ?t) (hand-empty) (reach-out))
    :effect (and (not (on-floor ?i ?t)) (not (hand-empty)) (holding ?i) (increase (total-cost) 3)))

  (:action put
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (holding ?i))
    :effect (and (not (holding ?i)) (hand-empty) (on ?i ?t) (increase (total-cost) 1)))

  (:action raise-tray
    :parameters ()
    :precondition (and)
    :effect (and (tray-up) (increase (total-cost) 1)))

  (:action extend-reach
    :parameters ()
    :precondition (and)
    :effect (and (reach-out) (increase (total-cost) 1))))
