; A courier van on a road network, in the shape of the FOND tireworlds: driving on a
; rough road may puncture a tyre (a `oneof` outcome, read as a hazard bound to the drive:
; docs/analysis.md 6b), and a flat van changes to the spare that lies where it stands.
; Unlike the shared benchmarks, the design has a partition.  Hidden: `drive-slow`, which
; never punctures (it costs three times a drive), made visible by the empowering
; `fit-run-flats` at a depot; and `patch`, which mends a flat anywhere with a kit, made
; visible by `stock-kit` at a depot.  Visible: `drive`, `change`.  A road with no spare at
; its end strands a van that punctures there -- unless it unlocked `patch` or drives slow.
;@ (:visible drive change)
;@ (:hidden (drive-slow :cost 2) (patch :cost 1))
;@ (:empowering (fit-run-flats :makes-visible (drive-slow))
;@              (stock-kit :makes-visible (patch)))

(define (domain van)
  (:requirements :strips :typing :negative-preconditions :non-deterministic :action-costs)
  (:types loc)
  (:predicates (at ?l - loc) (road ?a ?b - loc) (spare ?l - loc)
               (flat) (depot ?l - loc) (run-flats) (kit))
  (:functions (total-cost) - number)

  (:action drive
    :parameters (?a ?b - loc)
    :precondition (and (at ?a) (road ?a ?b) (not (flat)))
    :effect (and (increase (total-cost) 1)
                 (oneof (and (not (at ?a)) (at ?b))
                        (and (not (at ?a)) (at ?b) (flat)))))

  (:action drive-slow
    :parameters (?a ?b - loc)
    :precondition (and (at ?a) (road ?a ?b) (not (flat)) (run-flats))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 3)))

  (:action change
    :parameters (?l - loc)
    :precondition (and (at ?l) (flat) (spare ?l))
    :effect (and (not (flat)) (not (spare ?l)) (increase (total-cost) 1)))

  (:action patch
    :parameters ()
    :precondition (and (flat) (kit))
    :effect (and (not (flat)) (increase (total-cost) 2)))

  (:action fit-run-flats
    :parameters (?l - loc)
    :precondition (and (at ?l) (depot ?l) (not (run-flats)))
    :effect (and (run-flats) (increase (total-cost) 1)))

  (:action stock-kit
    :parameters (?l - loc)
    :precondition (and (at ?l) (depot ?l) (not (kit)))
    :effect (and (kit) (increase (total-cost) 1))))
