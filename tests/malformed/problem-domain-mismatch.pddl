; A problem for another domain than the one it is read with.
(define (problem move-one)
  (:domain warehouse)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1)))
