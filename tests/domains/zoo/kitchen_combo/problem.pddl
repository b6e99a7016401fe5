;   fryer - counter - aisle - dining - table
;             |
;            sink
; The table is reached only through the aisle and the dining room.
(define (problem lunch-rush)
  (:domain kitchen-robot)
  (:objects fryer counter sink aisle dining table - tile
            fries cup - item)
  (:init (at counter) (hand-empty) (sink sink)
         (link fryer counter) (link counter fryer)
         (link counter sink) (link sink counter)
         (link counter aisle) (link aisle counter)
         (link aisle dining) (link dining aisle)
         (link dining table) (link table dining)
         (on fries fryer) (on cup counter)
         (= (total-cost) 0))
  (:goal (on fries table))
  (:metric minimize (total-cost)))
