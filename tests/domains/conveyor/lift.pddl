; As problem.pddl, with a lift at b instead of a belt: it takes the courier to the goal
; after the step that brought it to b, or it does not come.
(define (problem conveyor-lift)
  (:domain conveyor-lift)
  (:objects s a1 a2 a3 b c d e g - place)
  (:init (at s)
         (corridor s a1) (corridor a1 a2) (corridor a2 a3) (corridor a3 g)
         (corridor s b) (corridor b c) (corridor c d) (corridor d e) (corridor e g)
         (lift b g))
  (:goal (at g)))
