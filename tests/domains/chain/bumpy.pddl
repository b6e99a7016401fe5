; The bumpy chain: a bump at c1 dents the walker, a second one breaks it.
(define (problem chain-bumpy)
  (:domain chain)
  (:objects c0 c1 c2 - cell)
  (:init (at c0) (link c0 c1) (link c1 c2) (far c0 c2) (home c0) (bumpy c1) (back c2 c1)
         (= (total-cost) 0))
  (:goal (at c2))
  (:metric minimize (total-cost)))
