; A warehouse robot that carries a box to the dock, played in a world afplan did not build.
;
; The world is warehouse.py beside this file: plain Python, its own map, its own oil,
; its own parked cart and its own loose gripper.  This file is only the agent's model of
; it: what the robot can do, and the hazards it has been told of.  A move off an oily
; cell skids the robot back where it came from (spill); a move into the parked cart's
; cell bumps it and it stays where it was (bump: that way is blocked); a move with the box
; may drop it where the robot was (drop: a loose grip).  Creeping (slow, behind the
; empowering slow-down) does not skid.
;
; The ";@" lines are afplan declarations; every other PDDL tool ignores them.

;@ (:visible move pick put)
;@ (:hidden (creep :cost 3))
;@ (:empowering (slow-down :makes-visible (creep)))
;@ (:hazard spill
;@   :parameters (?from ?to ?back - cell)
;@   :triggers (move)
;@   :source (and (at ?from) (oily ?from) (road ?back ?from))
;@   :effect (and (not (at ?from)) (at ?back))
;@   :class slippery)
;@ (:hazard bump
;@   :parameters (?from ?to - cell)
;@   :triggers (move)
;@   :source (and (at ?from) (road ?from ?to) (blocked ?from ?to))
;@   :effect (and)
;@   :class collision)
;@ (:hazard drop
;@   :parameters (?from ?to - cell ?b - box)
;@   :triggers (move)
;@   :source (and (at ?from) (road ?from ?to) (holding ?b) (loose-grip))
;@   :effect (and (not (at ?from)) (at ?to) (not (holding ?b)) (hand-empty) (box-at ?b ?from))
;@   :class grip)

(define (domain external-warehouse)
  (:requirements :strips :typing :action-costs)
  (:types cell box)
  (:predicates
    (at ?c - cell)
    (road ?from ?to - cell)
    (box-at ?b - box ?c - cell)
    (holding ?b - box)
    (hand-empty)
    (oily ?c - cell)
    (blocked ?from ?to - cell)
    (loose-grip)
    (slow))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (road ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action creep
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (road ?from ?to) (slow))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action slow-down
    :parameters ()
    :precondition (and)
    :effect (and (slow) (increase (total-cost) 1)))

  (:action pick
    :parameters (?b - box ?c - cell)
    :precondition (and (at ?c) (box-at ?b ?c) (hand-empty))
    :effect (and (not (box-at ?b ?c)) (not (hand-empty)) (holding ?b) (increase (total-cost) 1)))

  (:action put
    :parameters (?b - box ?c - cell)
    :precondition (and (at ?c) (holding ?b))
    :effect (and (not (holding ?b)) (hand-empty) (box-at ?b ?c) (increase (total-cost) 1))))
