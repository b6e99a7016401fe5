; A robot that greases its gripper on oily cells and smudges its lens in dusty ones.
; Only `wipe`, hidden behind `fetch-cloth`, mentions the grease; nothing mentions the
; smudge; `flicker` sets and clears the same atom in one effect.
;@ (:visible move)
;@ (:hidden wipe)
;@ (:empowering (fetch-cloth :makes-visible (wipe)))
;@ (:hazard grease
;@   :parameters (?p - place)
;@   :triggers (move)
;@   :source (and (at ?p) (oily ?p))
;@   :effect (greasy))
;@ (:hazard smudge
;@   :parameters (?p - place)
;@   :source (and (at ?p) (dusty ?p))
;@   :effect (and (smudged) (not (clean-lens))))
;@ (:hazard flicker
;@   :parameters (?p - place)
;@   :triggers (move)
;@   :source (at ?p)
;@   :effect (and (greasy) (not (greasy))))
;@ (:hazard gift
;@   :parameters (?p - place)
;@   :triggers (move)
;@   :source (and (at ?p) (cloth-at ?p))
;@   :effect (visible-wipe))

(define (domain grease)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (oily ?p - place) (dusty ?p - place)
               (cloth-at ?p - place) (greasy) (smudged) (clean-lens) (has-cloth))

  (:action move
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (road ?from ?to))
    :effect (and (not (at ?from)) (at ?to)))

  (:action wipe
    :parameters ()
    :precondition (and (greasy) (has-cloth))
    :effect (not (greasy)))

  (:action fetch-cloth
    :parameters ()
    :precondition (and)
    :effect (and (has-cloth) (not (has-cloth)) (has-cloth))))
