; A kitchen robot carrying dishes from the pantry to the pass, on a graph of
; tiles.  Shape: a hazard whose SOURCE IS KNOWN FROM THE START: the problem's
; initial state says which tile is the fryer zone (`(fryer-zone fryer)`), so a
; robust plan avoids carrying a dish off it from mission 1 on.  Hot fat spits:
; moving off the fryer tile with an uncovered dish in hand ruins the dish.  The
; short way to the pass crosses the fryer; the long way does not.  Antifragile
; because: the hidden `carry-covered` (made visible by the empowering
; `fetch-lid`, at the pantry) carries a covered dish off the fryer tile safely,
; which the mission that starts at the fryer (frying chips) needs.
;@ (:visible move grasp place)
;@ (:hidden (carry-covered :cost 2))
;@ (:empowering (fetch-lid :makes-visible (carry-covered)))
;@ (:hazard fat-spits
;@   :parameters (?t - tile ?d - dish)
;@   :triggers (move)
;@   :source (and (at ?t) (fryer-zone ?t) (holding ?d))
;@   :effect (and (not (holding ?d)) (hand-empty) (ruined ?d))
;@   :class hot-fat)

(define (domain fryer-kitchen)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types tile dish)
  (:predicates (at ?t - tile) (link ?a ?b - tile) (fryer-zone ?t - tile)
               (on ?d - dish ?t - tile) (holding ?d - dish) (hand-empty)
               (ruined ?d - dish) (lid-rack ?t - tile) (lid-on))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action carry-covered
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to) (lid-on))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 2)))

  (:action grasp
    :parameters (?d - dish ?t - tile)
    :precondition (and (at ?t) (on ?d ?t) (hand-empty))
    :effect (and (not (on ?d ?t)) (not (hand-empty)) (holding ?d) (increase (total-cost) 1)))

  (:action place
    :parameters (?d - dish ?t - tile)
    :precondition (and (at ?t) (holding ?d) (not (ruined ?d)))
    :effect (and (not (holding ?d)) (hand-empty) (on ?d ?t) (increase (total-cost) 1)))

  (:action fetch-lid
    :parameters (?t - tile)
    :precondition (and (at ?t) (lid-rack ?t) (not (lid-on)))
    :effect (and (lid-on) (increase (total-cost) 1))))
