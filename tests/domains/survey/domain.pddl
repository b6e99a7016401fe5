; A type declared twice in :types, as some IPC benchmarks have it ("area" under
; object, then "area" again on its own).  Fast Downward's translator accepts it;
; unified-planning 1.3.0's reader raises "Type area is declared more than once".
(define (domain survey)
  (:requirements :strips :typing)
  (:types area room - object area)
  (:predicates (at ?r - room) (link ?a ?b - room) (surveyed ?x - area))
  (:action move
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (link ?a ?b))
    :effect (and (not (at ?a)) (at ?b)))
  (:action survey
    :parameters (?r - room ?x - area)
    :precondition (at ?r)
    :effect (surveyed ?x)))
