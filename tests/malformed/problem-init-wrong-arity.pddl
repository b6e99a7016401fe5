; An initial atom with an argument missing.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c1) (free))
  (:goal (holding c1)))
