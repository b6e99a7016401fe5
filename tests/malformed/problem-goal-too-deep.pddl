; A goal nested deeper than 32 levels of parentheses.
(define (problem move-one)
  (:domain depot)
  (:objects a b - place c1 - crate)
  (:init (robot-at a) (at c1 b) (free))
  (:goal (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (holding c1)))))))))))))))))))))))))))))))))))))))))))
