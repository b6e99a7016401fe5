(define (problem light-the-lamp)
  (:domain lamp)
  (:init)
  (:goal (lit)))
