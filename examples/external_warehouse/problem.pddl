; The map: three rows of three cells; the box on the shelf at c2, the robot in its bay.
;   bay  c1  c2
;   c3   c4  c5
;   c6   c7  dock
(define (problem carry-one)
  (:domain external-warehouse)
  (:objects bay c1 c2 c3 c4 c5 c6 c7 dock - cell b1 - box)
  (:init (= (total-cost) 0) (at bay) (hand-empty) (box-at b1 c2)
         (road bay c1) (road c1 bay) (road c1 c2) (road c2 c1)
         (road c3 c4) (road c4 c3) (road c4 c5) (road c5 c4)
         (road c6 c7) (road c7 c6) (road c7 dock) (road dock c7)
         (road bay c3) (road c3 bay) (road c3 c6) (road c6 c3)
         (road c1 c4) (road c4 c1) (road c4 c7) (road c7 c4)
         (road c2 c5) (road c5 c2) (road c5 dock) (road dock c5))
  (:goal (box-at b1 dock))
  (:metric minimize (total-cost)))
