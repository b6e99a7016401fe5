; lander - plain - dunes - ridge - outcrop
;            |
;          crater
; The outcrop is reached only over the ridge.
(define (problem survey-sol-1)
  (:domain dusty-lens)
  (:objects lander plain dunes ridge outcrop crater - waypoint)
  (:init (at lander) (camera-clean)
         (link lander plain) (link plain lander)
         (link plain dunes) (link dunes plain)
         (link dunes ridge) (link ridge dunes)
         (link ridge outcrop) (link outcrop ridge)
         (link plain crater) (link crater plain)
         (= (total-cost) 0))
  (:goal (at outcrop))
  (:metric minimize (total-cost)))
