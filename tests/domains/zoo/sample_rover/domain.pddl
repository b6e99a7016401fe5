; A sample-return rover on a graph of sites.  Shape: a hazard bound to its
; trigger's ARGUMENTS: `:triggers ((drive ?from ?to))` sinks the rover only when
; it drives INTO a soft-sand site (`(soft ?to)`), leaving it `(stuck)` there;
; stuck, it cannot drive.  The only way to the crater crosses the soft dune.
; Antifragile because: the hidden `dig-out` (made visible by the empowering
; `unstow-shovel`) frees a stuck rover (resilient), and the hidden `crawl-drive`
; (made visible by `lower-tyre-pressure`) never sinks (robust).  Later missions
; are far from the dune: crawling there (cost 3 a leg, not 1) is over-cautious.
;@ (:visible drive collect)
;@ (:hidden (dig-out :cost 1) (crawl-drive :cost 2))
;@ (:empowering (unstow-shovel :makes-visible (dig-out))
;@              (lower-tyre-pressure :makes-visible (crawl-drive)))
;@ (:hazard sink
;@   :parameters (?from ?to - site)
;@   :triggers ((drive ?from ?to))
;@   :source (and (at ?from) (road ?from ?to) (soft ?to) (not (stuck)))
;@   :effect (and (not (at ?from)) (at ?to) (stuck))
;@   :class soft-ground)

(define (domain sample-rover)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types site)
  (:predicates (at ?s - site) (road ?a ?b - site) (soft ?s - site) (stuck)
               (sample-site ?s - site) (have-sample ?s - site)
               (shovel-out) (tyres-low))
  (:functions (total-cost) - number)

  (:action drive
    :parameters (?from ?to - site)
    :precondition (and (at ?from) (road ?from ?to) (not (stuck)))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 1)))

  (:action crawl-drive
    :parameters (?from ?to - site)
    :precondition (and (at ?from) (road ?from ?to) (not (stuck)) (tyres-low))
    :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 3)))

  (:action dig-out
    :parameters ()
    :precondition (and (stuck) (shovel-out))
    :effect (and (not (stuck)) (increase (total-cost) 2)))

  (:action collect
    :parameters (?s - site)
    :precondition (and (at ?s) (sample-site ?s) (not (stuck)))
    :effect (and (have-sample ?s) (increase (total-cost) 1)))

  (:action unstow-shovel
    :parameters ()
    :precondition (not (shovel-out))
    :effect (and (shovel-out) (increase (total-cost) 1)))

  (:action lower-tyre-pressure
    :parameters ()
    :precondition (not (tyres-low))
    :effect (and (tyres-low) (increase (total-cost) 1))))
