; A non-ASCII predicate name: Fast Downward reads ASCII names only.
(define (domain depot)
  (:requirements :strips :typing)
  (:types place crate)
  (:predicates (at ?c - crate ?p - place) (robot-at ?p - place) (holding ?c - crate) (free) (ölig ?p - place))
  (:action go
    :parameters (?from ?to - place)
    :precondition (robot-at ?from)
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action pick
    :parameters (?c - crate ?p - place)
    :precondition (and (robot-at ?p) (at ?c ?p) (free))
    :effect (and (holding ?c) (not (at ?c ?p)) (not (free)))))
