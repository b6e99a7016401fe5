; The courier's depot (domain.pddl) with a lift instead of a belt: it may take the
; courier up after any step that leaves it on the lift (lift-ride, after a step), half
; the time.  It is not the outcome of anything the courier does: FF-Replan may count on
; it only right after a step.
;@ (:visible step)
;@ (:hazard lift-ride
;@   :parameters (?p ?q - place)
;@   :source (and (at ?p) (lift ?p ?q))
;@   :effect (and (not (at ?p)) (at ?q))
;@   :class carried
;@   :probability 0.5)

(define (domain conveyor-lift)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (corridor ?from ?to - place) (lift ?from ?to - place))
  (:action step
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (corridor ?from ?to))
    :effect (and (not (at ?from)) (at ?to))))
