;   stairs - hall - pump-room          sump: below the pump room and the
;             |                         boiler room, a ladder up to the hall
;           boiler-room
(define (problem meter-round)
  (:domain flooded-cellar)
  (:objects stairs hall pump-room boiler-room sump - room)
  (:init (at stairs)
         (door stairs hall) (door hall stairs)
         (door hall pump-room) (door pump-room hall)
         (door hall boiler-room) (door boiler-room hall)
         (ladder sump hall)
         (channel pump-room sump) (channel boiler-room sump)
         (meter pump-room) (meter boiler-room))
  (:goal (read pump-room)))
