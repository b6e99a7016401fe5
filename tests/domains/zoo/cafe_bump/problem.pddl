; The cafe floor:
;
;   bar - aisle - crowd - window-table
;          |
;        corner-table    shelf - bench
;          |               |
;          +------ hall ---+
;
; The window table is reached only through the crowd in front of it.
(define (problem cafe-morning)
  (:domain cafe)
  (:objects bar aisle crowd window-table corner-table hall shelf bench - tile
            latte espresso jam - item)
  (:init (at bar) (hand-empty)
         (link bar aisle) (link aisle bar)
         (link aisle crowd) (link crowd aisle)
         (link crowd window-table) (link window-table crowd)
         (link aisle corner-table) (link corner-table aisle)
         (link corner-table hall) (link hall corner-table)
         (link hall shelf) (link shelf hall)
         (link shelf bench) (link bench shelf)
         (link bench hall) (link hall bench)
         (falls-to shelf bench)
         (on latte bar) (on espresso bar) (on jam shelf)
         (= (total-cost) 0))
  (:goal (on latte window-table))
  (:metric minimize (total-cost)))
