; A coin toss: its two outcomes never happen together, so heads in one and not heads in
; the other is no clash; the second toss adds and deletes (tails) in its first outcome.
(define (domain coin)
  (:requirements :strips :non-deterministic)
  (:predicates (heads) (tails))

  (:action toss
    :parameters ()
    :precondition (and)
    :effect (oneof (heads) (not (heads))))

  (:action toss-again
    :parameters ()
    :precondition (and)
    :effect (and (tails) (oneof (not (tails)) (heads)))))
