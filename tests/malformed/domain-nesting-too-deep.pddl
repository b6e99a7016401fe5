; A precondition nested deeper than afplan's limit of 32 levels of parentheses.
(define (domain depot)
  (:requirements :strips :typing)
  (:types place crate)
  (:predicates (at ?c - crate ?p - place) (robot-at ?p - place) (holding ?c - crate) (free))
  (:action go
    :parameters (?from ?to - place)
    :precondition (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (robot-at ?from)))))))))))))))))))))))))))))))))))))))))
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action pick
    :parameters (?c - crate ?p - place)
    :precondition (and (robot-at ?p) (at ?c ?p) (free))
    :effect (and (holding ?c) (not (at ?c ?p)) (not (free)))))
