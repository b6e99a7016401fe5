; The initial state names an object never declared.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c2 b) (free))
  (:goal (holding c1)))
