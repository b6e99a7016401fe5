; The kitchen:  fryer - counter - pass - table
;                          |
;                        drawer
(define (problem lunch-service)
  (:domain greasy-tongs)
  (:objects fryer counter drawer pass table - tile
            fries cup plate - item)
  (:init (at counter) (hand-empty)
         (link fryer counter) (link counter fryer)
         (link counter pass) (link pass counter)
         (link pass table) (link table pass)
         (link counter drawer) (link drawer counter)
         (drawer drawer)
         (on fries fryer) (on cup counter) (on plate pass))
  (:goal (on fries pass)))
