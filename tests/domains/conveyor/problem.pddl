; The direct way to the goal takes four steps (s a1 a2 a3 g); the side corridor from b
; is a long way round (b c d e g), but a belt at b runs straight to the goal.
(define (problem conveyor-belt)
  (:domain conveyor)
  (:objects s a1 a2 a3 b c d e g - place)
  (:init (at s)
         (corridor s a1) (corridor a1 a2) (corridor a2 a3) (corridor a3 g)
         (corridor s b) (corridor b c) (corridor c d) (corridor d e) (corridor e g)
         (belt b g))
  (:goal (at g)))
