; The roads to the pad (from home, and out of the pit) are one-way, and no lane leaves it:
; kneeling there strands the robot.
(define (problem stranding-p01)
  (:domain stranding)
  (:objects home mid goal pit pad - place)
  (:init (at home)
         (road home mid) (road mid goal) (hole mid pit)
         (low home goal)
         (road home pad) (road pit pad)
         (mat pad))
  (:goal (at goal)))
