; From the bay to the dock: three crawls through the aisle, or the long way
; round (seven moves) with one push through the door.
(define (problem warehouse-p01)
  (:domain warehouse)
  (:objects bay n1 n2 dock c1 c2 c3 c4 c5 west east - place)
  (:init
    (at bay)
    (aisle bay n1) (aisle n1 n2) (aisle n2 dock)
    (road bay c1) (road c1 c2) (road c2 c3) (road c3 c4) (road c4 c5) (road c5 west)
    (road c1 bay) (road c2 c1) (road c3 c2) (road c4 c3) (road c5 c4) (road west c5)
    (door west east) (door east west)
    (road east dock) (road dock east)
    (wet c3))
  (:goal (at dock)))
