; A lamp behind a switch: pressing the switch lights the lamp only when it is powered --
; a conditional effect, which Fast Downward's LM-cut (the 'optimal' configuration) refuses.
(define (domain lamp)
  (:requirements :strips :conditional-effects)
  (:predicates (powered) (lit))

  (:action plug-in
    :parameters ()
    :precondition (and)
    :effect (powered))

  (:action press
    :parameters ()
    :precondition (and)
    :effect (when (powered) (lit))))
