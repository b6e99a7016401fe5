; As problem.pddl, with a low passage from the pad back home: once crawl is visible the
; robot crawls home and along the lane to the goal -- from the start, or after a fall, out
; of the pit by way of the pad.
(define (problem stranding-p02)
  (:domain stranding)
  (:objects home mid goal pit pad - place)
  (:init (at home)
         (road home mid) (road mid goal) (hole mid pit)
         (low home goal)
         (road home pad) (road pit pad) (low pad home)
         (mat pad))
  (:goal (at goal)))
