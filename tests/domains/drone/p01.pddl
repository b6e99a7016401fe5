; The drone's 4x4 town: four cells of tower blocks in the middle (not free),
; the depot at c0_0, the customer at c3_3.  The wind over c0_2 is known;
; the scenario's [world] holds the gusts nobody has charted yet.  The wind
; blows from the north-east: downwind is west, or south where west is a tower.
(define (problem drone-p01)
  (:domain drone)
  (:objects c0_0 c1_0 c2_0 c3_0 c0_1 c1_1 c2_1 c3_1 c0_2 c1_2 c2_2 c3_2 c0_3 c1_3 c2_3 c3_3 - cell)
  (:init
    (at c0_0) (windy c0_2)
    (free c0_0) (free c1_0) (free c2_0) (free c3_0) (free c0_1) (free c3_1) (free c0_2) (free c3_2) (free c0_3) (free c1_3) (free c2_3) (free c3_3)
    (adj c0_0 c1_0) (adj c0_0 c0_1) (adj c1_0 c2_0) (adj c1_0 c0_0) (adj c1_0 c1_1) (adj c2_0 c3_0)
    (adj c2_0 c1_0) (adj c2_0 c2_1) (adj c3_0 c2_0) (adj c3_0 c3_1) (adj c0_1 c1_1) (adj c0_1 c0_2)
    (adj c0_1 c0_0) (adj c1_1 c2_1) (adj c1_1 c0_1) (adj c1_1 c1_2) (adj c1_1 c1_0) (adj c2_1 c3_1)
    (adj c2_1 c1_1) (adj c2_1 c2_2) (adj c2_1 c2_0) (adj c3_1 c2_1) (adj c3_1 c3_2) (adj c3_1 c3_0)
    (adj c0_2 c1_2) (adj c0_2 c0_3) (adj c0_2 c0_1) (adj c1_2 c2_2) (adj c1_2 c0_2) (adj c1_2 c1_3)
    (adj c1_2 c1_1) (adj c2_2 c3_2) (adj c2_2 c1_2) (adj c2_2 c2_3) (adj c2_2 c2_1) (adj c3_2 c2_2)
    (adj c3_2 c3_3) (adj c3_2 c3_1) (adj c0_3 c1_3) (adj c0_3 c0_2) (adj c1_3 c2_3) (adj c1_3 c0_3)
    (adj c1_3 c1_2) (adj c2_3 c3_3) (adj c2_3 c1_3) (adj c2_3 c2_2) (adj c3_3 c2_3) (adj c3_3 c3_2)
    (downwind c1_0 c0_0) (downwind c2_0 c1_0) (downwind c3_0 c2_0) (downwind c0_1 c0_0) (downwind c3_1 c3_0)
    (downwind c0_2 c0_1) (downwind c3_2 c3_1) (downwind c0_3 c0_2) (downwind c1_3 c0_3) (downwind c2_3 c1_3)
    (downwind c3_3 c2_3)
    (= (total-cost) 0))
  (:goal (at c3_3))
  (:metric minimize (total-cost)))
