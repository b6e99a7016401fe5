; The kitchen robot again, without a sink: once the gripper is greasy it stays
; greasy.  Shape: a state hazard that holds everywhere, whose only remedy is
; HIDDEN.  Grasping the oily fries greases the gripper; while greasy, a plain
; `grasp` anywhere may fumble and drop the item on the floor.  Antifragile
; because: the empowering `fetch-tongs` (at the drawer) fits the tongs and makes
; visible `grasp-with-tongs`, which never fumbles (robust), and
; `lift-with-tongs`, which picks a dropped item off the floor (resilient).
;@ (:visible move grasp place)
;@ (:hidden (grasp-with-tongs :cost 2) (lift-with-tongs :cost 2))
;@ (:empowering (fetch-tongs :makes-visible (grasp-with-tongs lift-with-tongs)))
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

(define (domain greasy-tongs)
  (:requirements :strips :typing :negative-preconditions)
  (:types tile item)
  (:predicates (at ?t - tile) (link ?a ?b - tile) (on ?i - item ?t - tile)
               (on-floor ?i - item ?t - tile) (holding ?i - item) (hand-empty)
               (greasy) (oily ?i - item) (drawer ?t - tile) (tongs-fitted))

  (:action move
    :parameters (?from ?to - tile)
    :precondition (and (at ?from) (link ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))

  (:action grasp
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on ?i ?t) (hand-empty))
    :effect (and (not (on ?i ?t)) (not (hand-empty)) (holding ?i)))

  (:action grasp-with-tongs
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on ?i ?t) (hand-empty) (tongs-fitted))
    :effect (and (not (on ?i ?t)) (not (hand-empty)) (holding ?i)))

  (:action lift-with-tongs
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (on-floor ?i ?t) (hand-empty) (tongs-fitted))
    :effect (and (not (on-floor ?i ?t)) (not (hand-empty)) (holding ?i)))

  (:action place
    :parameters (?i - item ?t - tile)
    :precondition (and (at ?t) (holding ?i))
    :effect (and (not (holding ?i)) (hand-empty) (on ?i ?t)))

  (:action fetch-tongs
    :parameters (?t - tile)
    :precondition (and (at ?t) (drawer ?t) (not (tongs-fitted)))
    :effect (tongs-fitted)))
