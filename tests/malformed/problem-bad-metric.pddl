; A metric without a direction.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1))
  (:metric (total-cost)))
