; The slippery chain: walking on from c1 slips back to c0.
(define (problem chain-p01)
  (:domain chain)
  (:objects c0 c1 c2 - cell)
  (:init (at c0) (link c0 c1) (link c1 c2) (far c0 c2) (home c0) (slippery c1) (back c2 c1)
         (= (total-cost) 0))
  (:goal (at c2))
  (:metric minimize (total-cost)))
