;   pantry - fryer - pass
;     |               |
;   prep  -  hall  ---+
; The fryer zone is known: it is in the initial state.
(define (problem evening-service)
  (:domain fryer-kitchen)
  (:objects pantry fryer pass prep hall - tile
            soup salad chips bread - dish)
  (:init (at pantry) (hand-empty) (fryer-zone fryer) (lid-rack pantry)
         (link pantry fryer) (link fryer pantry)
         (link fryer pass) (link pass fryer)
         (link pantry prep) (link prep pantry)
         (link prep hall) (link hall prep)
         (link hall pass) (link pass hall)
         (on soup pantry) (on salad pantry) (on chips fryer) (on bread pantry)
         (= (total-cost) 0))
  (:goal (on soup pass))
  (:metric minimize (total-cost)))
