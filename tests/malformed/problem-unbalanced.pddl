; The goal's list is never closed.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1)
