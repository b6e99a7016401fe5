;   workshop - entrance - gallery - shaft - face
;                            |
;                          store
; The face is reached only through the shaft.
(define (problem rescue-shift)
  (:domain mine-rockfall)
  (:objects workshop entrance gallery shaft face store - section)
  (:init (at entrance) (workshop workshop)
         (tunnel workshop entrance) (tunnel entrance workshop)
         (tunnel entrance gallery) (tunnel gallery entrance)
         (tunnel gallery shaft) (tunnel shaft gallery)
         (tunnel shaft face) (tunnel face shaft)
         (tunnel gallery store) (tunnel store gallery)
         (= (total-cost) 0))
  (:goal (at face))
  (:metric minimize (total-cost)))
