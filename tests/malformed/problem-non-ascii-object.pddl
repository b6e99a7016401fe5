; A non-ASCII object name.
(define (problem move-one)
  (:domain depot)
  (:objects a b café - place c1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1)))
