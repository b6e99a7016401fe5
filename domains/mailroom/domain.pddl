; A mail robot in an office block: corridors on each floor, lifts between them.  Where
; hiding has a price: the hidden `ride` (a lift, cheaper than the stairs) is strictly
; better than the visible `climb`, made visible by the empowering `get-badge` at the
; front desk, and no hazard needs it -- a slip on a wet corridor knocks the robot over,
; and the visible `stand-up` recovers.  An antifragile agent that unlocks only what a
; hazard calls for never rides the lift; an agent with every action visible does.
;@ (:visible walk climb stand-up)
;@ (:hidden (ride :cost 1))
;@ (:empowering (get-badge :makes-visible (ride)))
;@ (:hazard slip
;@   :parameters (?p - place)
;@   :triggers (walk climb)
;@   :source (and (at ?p) (wet ?p) (not (down)))
;@   :effect (down)
;@   :class slippery)

(define (domain mailroom)
  (:requirements :strips :typing :negative-preconditions :action-costs)
  (:types place)
  (:predicates (at ?p - place) (corridor ?a ?b - place) (stairs ?a ?b - place) (lift ?a ?b - place)
               (wet ?p - place) (down) (desk ?p - place) (badge))
  (:functions (total-cost) - number)

  (:action walk
    :parameters (?a ?b - place)
    :precondition (and (at ?a) (corridor ?a ?b) (not (down)))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 1)))

  (:action climb
    :parameters (?a ?b - place)
    :precondition (and (at ?a) (stairs ?a ?b) (not (down)))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 4)))

  (:action ride
    :parameters (?a ?b - place)
    :precondition (and (at ?a) (lift ?a ?b) (not (down)) (badge))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 1)))

  (:action stand-up
    :parameters ()
    :precondition (down)
    :effect (and (not (down)) (increase (total-cost) 1)))

  (:action get-badge
    :parameters (?p - place)
    :precondition (and (at ?p) (desk ?p) (not (badge)))
    :effect (and (badge) (increase (total-cost) 1))))
