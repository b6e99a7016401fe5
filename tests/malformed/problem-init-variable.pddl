; A variable in the initial state.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at ?x) (at c1 b) (free))
  (:goal (holding c1)))
