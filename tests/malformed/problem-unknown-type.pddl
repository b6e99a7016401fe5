; An object of a type the domain does not declare.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - box)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (holding c1)))
