; Three floors of three rooms: a corridor along each floor, stairs at the west end, the
; lift at the east end; the front desk in the lobby.
(define (problem mailroom-p01)
  (:domain mailroom)
  (:objects lobby g1 g2 f1a f1b f1c f2a f2b f2c - place)
  (:init (at lobby) (desk lobby)
         (corridor lobby g1) (corridor g1 lobby) (corridor g1 g2) (corridor g2 g1)
         (corridor f1a f1b) (corridor f1b f1a) (corridor f1b f1c) (corridor f1c f1b)
         (corridor f2a f2b) (corridor f2b f2a) (corridor f2b f2c) (corridor f2c f2b)
         (stairs lobby f1a) (stairs f1a lobby) (stairs f1a f2a) (stairs f2a f1a)
         (lift g2 f1c) (lift f1c g2) (lift f1c f2c) (lift f2c f1c)
         (= (total-cost) 0))
  (:goal (at f2c))
  (:metric minimize (total-cost)))
