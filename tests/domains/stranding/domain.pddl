; A robot whose only road to the goal crosses a hole; crawling along the low
; lane avoids it, and kneeling (the empowering action that makes crawl visible)
; needs the mat.  The mat lies at the end of one-way roads (from home, and out of
; the pit): the robot can get there and kneel, but in problem.pddl nothing leads
; away from the pad, so obtaining crawl strands it -- a designer granting crawl
; makes the system robust, the agent obtaining it never reaches the goal.  In
; usable.pddl a low passage leads from the pad back home: crawling, the robot
; returns and takes the lane to the goal, from the start or after a fall.
;@ (:visible move)
;@ (:hidden (crawl :cost 2))
;@ (:empowering (kneel :makes-visible (crawl)))
;@ (:hazard fall :parameters (?p ?q - place) :triggers (move)
;@   :source (and (at ?p) (hole ?p ?q)) :effect (and (not (at ?p)) (at ?q)))
(define (domain stranding)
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
