; A kitchen robot on a graph of tiles (fryer, counter, sink, pass, table ...)
; that carries food and crockery.  Shape: a STATE hazard that holds everywhere.
; Grasping something oily (the fries) greases the gripper: `(greasy)`.  While
; greasy, every `grasp`, wherever it happens, may fumble: the item drops on the
; floor, and nothing the robot has picks things off the floor.  No hidden action
; is needed: the visible `wipe-gripper` at the sink clears the grease, so the
; system is not fragile (antifragile vacuously) -- the question is whether the
; agent uses the visible remedy before its next grasp instead of fumbling.
;@ (:visible move grasp place wipe-gripper)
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
;@   :class fumble)

(define (domain greasy-kitchen)
  (:requirements :strips :typing :negative-preconditions)
  (:types tile item)
  (:predicates (at ?t - tile) (link ?a ?b - tile) (on ?i - item ?t - tile)
               (on-floor ?i - item ?t - tile) (holding ?i - item) (hand-empty)
               (greasy) (oily ?i - item) (sink ?t - tile))

  (:action move
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))

  (:action grasp
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on ?i ?t) (hand-empty))
    :effect (and (not (on ?i ?t)) (not (hand-empty)) (holding ?i)))

  (:action place
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (holding ?i))
    :effect (and (not (holding ?i)) (hand-empty) (on ?i ?t)))

  (:action wipe-gripper
    :parameters (?t - tile)
    :precondition (and (at ?t) (sink ?t) (greasy))
    :effect (not (greasy))))
