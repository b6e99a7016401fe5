; A floor-scrubber robot on a 5x3 GRID of cells cX_Y.  Shape: two hazard
; CLASSES generalised by `:class`.  Slippery: oil and ice make it skid over as
; it drives off them (`(toppled)`).  Sticky: glue and tar catch its wheels as it
; drives off them (`(wheels-stuck)`).  Oil and ice are one class, glue and tar
; another: what the agent learned on oil should serve on ice without a fresh
; analysis, and glue's remedy on tar.  Antifragile because: the hidden `creep`
; (made visible by `engage-studs`) never skids (robust on slippery cells), the
; hidden `right-self` (made visible by `extend-outriggers`) gets a toppled robot
; up, and the hidden `rock-free` (made visible by `heat-wheels`) frees stuck
; wheels (creep gets stuck too).  Glue and tar catch half the time
; (`:probability 0.5`): nothing leaves them without risk, so if they always
; caught, no agent could ever get off them.
;@ (:visible move)
;@ (:hidden (creep :cost 2) (right-self :cost 1) (rock-free :cost 1))
;@ (:empowering (engage-studs :makes-visible (creep))
;@              (extend-outriggers :makes-visible (right-self))
;@              (heat-wheels :makes-visible (rock-free)))
;@ (:hazard oil-skid :parameters (?c - cell) :triggers (move)
;@   :source (and (at ?c) (oil ?c) (not (toppled))) :effect (toppled) :class slippery)
;@ (:hazard ice-skid :parameters (?c - cell) :triggers (move)
;@   :source (and (at ?c) (ice ?c) (not (toppled))) :effect (toppled) :class slippery)
;@ (:hazard glue-catch :parameters (?c - cell) :triggers (move creep)
;@   :source (and (at ?c) (glue ?c) (not (wheels-stuck))) :effect (wheels-stuck) :class sticky
;@   :probability 0.5)
;@ (:hazard tar-catch :parameters (?c - cell) :triggers (move creep)
;@   :source (and (at ?c) (tar ?c) (not (wheels-stuck))) :effect (wheels-stuck) :class sticky
;@   :probability 0.5)

(define (domain floor-scrubber)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types cell)
  (:predicates (at ?c - cell) (adj ?a ?b - cell)
               (oil ?c - cell) (ice ?c - cell) (glue ?c - cell) (tar ?c - cell)
               (toppled) (wheels-stuck) (studs-on) (outriggers-out) (wheels-hot))
  (:functions (total-cost) - number)

  (:action move
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (not (toppled)) (not (wheels-stuck)))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action creep
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (not (toppled)) (not (wheels-stuck)) (studs-on))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action right-self
    :parameters ()
    :precondition (and (toppled) (outriggers-out))
    :effect (and (not (toppled)) (increase (total-cost) 2)))

  (:action rock-free
    :parameters ()
    :precondition (and (wheels-stuck) (wheels-hot))
    :effect (and (not (wheels-stuck)) (increase (total-cost) 2)))

  (:action engage-studs :parameters () :precondition (not (studs-on))
    :effect (and (studs-on) (increase (total-cost) 1)))
  (:action extend-outriggers :parameters () :precondition (not (outriggers-out))
    :effect (and (outriggers-out) (increase (total-cost) 1)))
  (:action heat-wheels :parameters () :precondition (not (wheels-hot))
    :effect (and (wheels-hot) (increase (total-cost) 1))))
