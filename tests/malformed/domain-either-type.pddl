; An either type for a constant: either types are for parameters and variables only.
(define (domain depot)
  (:requirements :strips :typing)
  (:types place crate)
  (:constants dock - (either place crate))
  (:predicates (at ?c - crate ?p - place) (robot-at ?p - place) (holding ?c - crate) (free))
  (:action go
    :parameters (?from ?to - (either place crate))
    :precondition (robot-at ?from)
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action pick
    :parameters (?c - crate ?p - place)
    :precondition (and (robot-at ?p) (at ?c ?p) (free))
    :effect (and (holding ?c) (not (at ?c ?p)) (not (free)))))
