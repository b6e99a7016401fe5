; A delivery drone on a 4x4 grid of cells, written from the README's
; "Authoring a domain" section by someone who did not write afplan's domains.
;
; Visible: fly (one cell to a free neighbour).  Hidden: hover-climb (climb
; above the gusts and hover across: slow, but the wind cannot push it), made
; visible by the empowering action deploy-stabiliser.  The wind blows from the
; north-east: in a windy cell a gust pushes the drone, as it flies off, back one
; cell downwind (the problem says which cell that is).
;
; The ";@" lines are afplan declarations; other PDDL tools ignore them.

;@ (:visible fly)
;@ (:hidden (hover-climb :cost 2))
;@ (:empowering (deploy-stabiliser :makes-visible (hover-climb)))
;@ (:hazard gust
;@   :parameters (?from ?back - cell)
;@   :triggers (fly)
;@   :source (and (at ?from) (windy ?from) (downwind ?from ?back))
;@   :effect (and (not (at ?from)) (at ?back))
;@   :class turbulence)

(define (domain drone)
  (:requirements :strips :typing :action-costs)
  (:types cell)
  (:predicates
    (at ?c - cell)
    (adj ?from ?to - cell)
    (free ?c - cell)
    (windy ?c - cell)
    (downwind ?from ?back - cell)
    (stabiliser-on))
  (:functions (total-cost) - number)

  (:action fly
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (free ?to))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action hover-climb
    :parameters (?from ?to - cell)
    :precondition (and (at ?from) (adj ?from ?to) (free ?to) (stabiliser-on))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action deploy-stabiliser
    :parameters ()
    :precondition (and)
    :effect (and (stabiliser-on) (increase (total-cost) 1))))
