; A robot whose only road crosses a hole; crawling along the low lane avoids it,
; but kneeling (the empowering action that makes crawl visible) needs the mat,
; and in problem.pddl no road leads to the mat.  A designer granting crawl (its
; visibility on from the start) makes the system robust; the agent can never
; obtain it itself.  In reachable.pddl a road leads to the mat and back.
;@ (:visible move)
;@ (:hidden (crawl :cost 2))
;@ (:empowering (kneel :makes-visible (crawl)))
;@ (:hazard fall :parameters (?p ?q - place) :triggers (move)
;@   :source (and (at ?p) (hole ?p ?q)) :effect (and (not (at ?p)) (at ?q)))
(define (domain unobtainable)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (low ?a ?b - place) (hole ?p ?q - place)
               (mat ?p - place) (knees))
  (:action move :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action crawl :parameters (?a ?b - place)
    :precondition (and (at ?a) (low ?a ?b)) :effect (and (not (at ?a)) (at ?b)))
  (:action kneel :parameters (?p - place)
    :precondition (and (at ?p) (mat ?p)) :effect (knees)))
