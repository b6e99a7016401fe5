;   crater - dune - plain - lander - flats - vent
; The crater is reached only through the dune; the vent only over the flats.
(define (problem sample-return-season)
  (:domain rover-storms)
  (:objects lander plain dune crater flats vent - site)
  (:init (at lander) (panels-clean) (sample-site crater) (sample-site vent)
         (road lander plain) (road plain lander)
         (road plain dune) (road dune plain)
         (road dune crater) (road crater dune)
         (road lander flats) (road flats lander)
         (road flats vent) (road vent flats)
         (= (total-cost) 0))
  (:goal (have-sample crater))
  (:metric minimize (total-cost)))
