; The paper's case study: a wheeled robot in a warehouse on a sparse 5x6 grid.
;
; Visible: MOVE (one cell ahead, only when centred in its cell) and TURN.
; Hidden: smallMOVE (one third of a cell ahead, on the finer grid of offsets
; within a cell) and smallTURN, which need the fine-localisation sensors: the
; empowering action enable-fine-sensors switches them on and makes both
; visible.  Offsets are the 3x3 sub-cells of a cell: mid (centred) and the
; eight around it, named by compass point.
;
; Hazards (environment actions): on a slippery surface -- oil, ice or sand --
; a MOVE or TURN makes the robot skid sideways (at right angles to its
; heading) into a free neighbouring cell, where it comes to rest off-centre on
; the edge it slid in by.  MOVE needs the robot
; centred, so the coarse actions alone cannot recover; the small actions can.
; Small steps do not slip (they are slow and careful).
;
; Costs: a coarse move costs 2 for a whole cell, a small step 6 for a third of
; one (slow and careful): crossing a cell with small steps costs 18, nine times
; as much.  Turns cost 1.
;
; The ";@" lines are afplan declarations; other PDDL tools ignore them.

;@ (:visible move turn)
;@ (:hidden (small-move :cost 3) (small-turn :cost 2))
;@ (:empowering (enable-fine-sensors :makes-visible (small-move small-turn) :cost 2))
;@
;@ (:hazard oil-slip
;@   :parameters (?c ?n - cell ?h ?d - dir ?o ?no - offset)
;@   :triggers (move turn)
;@   :source (and (at ?c) (oil ?c) (facing ?h) (rotate ?h ?d) (adj ?c ?n ?d) (free ?n)
;@                (fine-pos ?o) (landing ?d ?no))
;@   :effect (and (not (at ?c)) (at ?n) (not (fine-pos ?o)) (fine-pos ?no))
;@   :class slippery)
;@ (:hazard ice-slip
;@   :parameters (?c ?n - cell ?h ?d - dir ?o ?no - offset)
;@   :triggers (move turn)
;@   :source (and (at ?c) (ice ?c) (facing ?h) (rotate ?h ?d) (adj ?c ?n ?d) (free ?n)
;@                (fine-pos ?o) (landing ?d ?no))
;@   :effect (and (not (at ?c)) (at ?n) (not (fine-pos ?o)) (fine-pos ?no))
;@   :class slippery)
;@ (:hazard sand-slip
;@   :parameters (?c ?n - cell ?h ?d - dir ?o ?no - offset)
;@   :triggers (move turn)
;@   :source (and (at ?c) (sand ?c) (facing ?h) (rotate ?h ?d) (adj ?c ?n ?d) (free ?n)
;@                (fine-pos ?o) (landing ?d ?no))
;@   :effect (and (not (at ?c)) (at ?n) (not (fine-pos ?o)) (fine-pos ?no))
;@   :class slippery)

(define (domain robot)
  (:requirements :strips :typing :equality :negative-preconditions
                 :disjunctive-preconditions :conditional-effects :action-costs)
  (:types cell dir offset)
  (:constants mid n ne e se s sw w nw - offset)
  (:predicates
    (at ?c - cell)
    (facing ?d - dir)
    (fine-pos ?o - offset)
    (adj ?from ?to - cell ?d - dir)
    (free ?c - cell)
    (rotate ?d ?nd - dir)
    (step ?o ?no - offset ?d - dir)
    (cross ?o ?no - offset ?d - dir)
    (landing ?d - dir ?o - offset)
    (fine-sensors-on)
    (oil ?c - cell)
    (ice ?c - cell)
    (sand ?c - cell))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - cell ?d - dir)
    :precondition (and (at ?from) (facing ?d) (fine-pos mid) (adj ?from ?to ?d) (free ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 2)))

  (:action turn
    :parameters (?d ?nd - dir)
    :precondition (and (facing ?d) (rotate ?d ?nd))
    :effect (and (not (facing ?d)) (facing ?nd) (increase (total-cost) 1)))

  (:action small-move
    :parameters (?from ?to - cell ?o ?no - offset ?d - dir)
    :precondition (and (fine-sensors-on) (at ?from) (fine-pos ?o) (facing ?d)
                       (or (and (= ?from ?to) (step ?o ?no ?d))
                           (and (adj ?from ?to ?d) (free ?to) (cross ?o ?no ?d))))
    :effect (and (not (fine-pos ?o)) (fine-pos ?no)
                 (when (not (= ?from ?to)) (and (not (at ?from)) (at ?to)))
                 (increase (total-cost) 6)))

  (:action small-turn
    :parameters (?d ?nd - dir)
    :precondition (and (fine-sensors-on) (facing ?d) (rotate ?d ?nd))
    :effect (and (not (facing ?d)) (facing ?nd) (increase (total-cost) 1)))

  (:action enable-fine-sensors
    :parameters ()
    :precondition (and)
    :effect (and (fine-sensors-on) (increase (total-cost) 1))))
