; As problem.pddl, with a low passage from the pad back home: once crawl is visible
; the robot crawls home and along the lane to the goal.
(define (problem stranding-p02)
  (:domain stranding)
  (:objects home mid goal pit pad - place)
  (:init (at home)
         (road home mid) (road mid goal) (hole mid pit)
         (low home goal)
         (road home pad) (low pad home)
         (mat pad))
  (:goal (at goal)))
