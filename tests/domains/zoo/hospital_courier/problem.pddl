; The hospital: the ward hangs off the corridor; the pharmacy is reached from the
; store or the corridor.
;
;   dock - lobby - store - pharmacy
;            \               /
;             \- corridor --/
;                  |
;                 ward
(define (problem hospital-rounds)
  (:domain hospital-courier)
  (:objects dock lobby store pharmacy corridor ward - place)
  (:init (at dock)
         (link dock lobby) (link lobby dock)
         (link lobby store) (link store lobby)
         (link store pharmacy) (link pharmacy store)
         (link lobby corridor) (link corridor lobby)
         (link corridor pharmacy) (link pharmacy corridor)
         (link corridor ward) (link ward corridor)
         (= (total-cost) 0))
  (:goal (at ward))
  (:metric minimize (total-cost)))
