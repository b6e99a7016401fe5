;   dock - hall - freezer-a - freezer-b
;            |
;          office
(define (problem cold-store-shift)
  (:domain cold-store)
  (:objects dock hall office freezer-a freezer-b - room
            b0 b1 b2 b3 b4 b5 b6 - level)
  (:init (at dock) (battery b6) (full b6) (dock dock)
         (next b6 b5) (next b5 b4) (next b4 b3) (next b3 b2) (next b2 b1) (next b1 b0)
         (link dock hall) (link hall dock)
         (link hall office) (link office hall)
         (link hall freezer-a) (link freezer-a hall)
         (link freezer-a freezer-b) (link freezer-b freezer-a)
         (= (total-cost) 0))
  (:goal (at freezer-b))
  (:metric minimize (total-cost)))
