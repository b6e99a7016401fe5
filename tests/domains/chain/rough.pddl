; Every hazard at once: walking on from c1 may trip (0.3), slip or fall, and the gust at c2 may blow it back.
(define (problem chain-rough)
  (:domain chain)
  (:objects c0 c1 c2 - cell)
  (:init (at c0) (link c0 c1) (link c1 c2) (far c0 c2) (home c0) (slippery c1) (crumbling c1) (rough c1) (windy c2) (back c2 c1)
         (= (total-cost) 0))
  (:goal (at c2))
  (:metric minimize (total-cost)))
