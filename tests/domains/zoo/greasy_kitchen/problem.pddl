; The kitchen:  fryer - counter - pass - table
;                          |
;                        sink
(define (problem dinner-service)
  (:domain greasy-kitchen)
  (:objects fryer counter sink pass table - tile
            fries cup plate - item)
  (:init (at counter) (hand-empty)
         (link fryer counter) (link counter fryer)
         (link counter pass) (link pass counter)
         (link pass table) (link table pass)
         (link counter sink) (link sink counter)
         (sink sink)
         (on fries fryer) (on cup counter) (on plate sink))
  (:goal (on fries pass)))
