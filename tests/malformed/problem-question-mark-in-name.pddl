; A '?' inside a name: Fast Downward splits the name there.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c?1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1)))
