; A courier in a depot of one-way corridors, where a hazard can help: a conveyor belt
; may catch it as it steps off the belt's start and carry it to the belt's end instead
; (belt-ride, instead of the step), half the time.  FF-Replan's all-outcomes
; determinisation counts on it; when it does not happen, it replans.
;@ (:visible step)
;@ (:hazard belt-ride
;@   :parameters (?p ?q - place)
;@   :triggers (step)
;@   :source (and (at ?p) (belt ?p ?q))
;@   :effect (and (not (at ?p)) (at ?q))
;@   :class carried
;@   :probability 0.5)

(define (domain conveyor)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (corridor ?from ?to - place) (belt ?from ?to - place))
  (:action step
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (corridor ?from ?to))
    :effect (and (not (at ?from)) (at ?to))))
