; A delivery robot in a cold store, on a graph of rooms, with its battery
; charge as objects: `(battery ?l)` and `(next ?higher ?lower)`, six levels.
; Shape: a RESOURCE DRAIN.  Every move uses one level; in the freezers the cold
; saps the battery, and a move out of a cold room may use a second level.  At b0
; the robot cannot move.  It recharges at the dock (visible).  Antifragile
; because: the hidden `slow-move` (made visible by the empowering
; `enable-eco-mode`) keeps the battery warm and never drains extra, so the way
; out of the freezers always has enough charge (robust).
;@ (:visible move recharge)
;@ (:hidden (slow-move :cost 2))
;@ (:empowering (enable-eco-mode :makes-visible (slow-move)))
;@ (:hazard cold-drain
;@   :parameters (?from ?to - room ?h ?l ?ll - level)
;@   :triggers ((move ?from ?to ?h ?l))
;@   :source (and (at ?from) (link ?from ?to) (cold ?from) (battery ?h) (next ?h ?l) (next ?l ?ll))
;@   :effect (and (not (at ?from)) (at ?to) (not (battery ?h)) (battery ?ll))
;@   :class drain)

(define (domain cold-store)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types room level)
  (:predicates (at ?r - room) (link ?a ?b - room) (cold ?r - room) (dock ?r - room)
               (battery ?l - level) (next ?higher ?lower - level) (full ?l - level)
               (eco-mode))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - room ?h ?l - level)
    :precondition (and (at ?from) (link ?from ?to) (battery ?h) (next ?h ?l))
    :effect (and (not (at ?from)) (at ?to) (not (battery ?h)) (battery ?l)
                 (increase (total-cost) 1)))

  (:action slow-move
    :parameters (?from ?to - room ?h ?l - level)
    :precondition (and (at ?from) (link ?from ?to) (battery ?h) (next ?h ?l) (eco-mode))
    :effect (and (not (at ?from)) (at ?to) (not (battery ?h)) (battery ?l)
                 (increase (total-cost) 3)))

  (:action recharge
    :parameters (?r - room ?l ?f - level)
    :precondition (and (at ?r) (dock ?r) (battery ?l) (full ?f) (not (full ?l)))
    :effect (and (not (battery ?l)) (battery ?f) (increase (total-cost) 2)))

  (:action enable-eco-mode
    :parameters ()
    :precondition (not (eco-mode))
    :effect (and (eco-mode) (increase (total-cost) 1))))
