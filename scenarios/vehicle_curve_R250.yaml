# The Manchester benchmark passenger vehicle 1 (a car body on two bogies, four wheelsets) on the
# track of curve_R250.yaml at its speed: 10 m tangent, 50 m clothoid with linear cant run-out,
# 50 m of R = 250 m with 110 mm cant, 70 km/h (uncompensated lateral acceleration 0.79 m/s^2).
#
# Solid wheelsets with TKS wheels, the vehicle's own design (the other designs: vehicle.wheelset,
# vehicle.flange as in curve_R250.yaml). The vehicle is 21.56 m long from the leading to the
# trailing wheelset: it starts with its centre at the track's start (the trailing half on the
# straight track held before it, the leading wheelset 0.8 m into the transition) and runs until
# the leading wheelset reaches the end: the car body's centre is then 39 m into the curve, the
# trailing bogie 29.5 m.
type: run
extends: curve_R250.yaml
description: Manchester vehicle 1 (car body on two bogies) through R = 250 m, cant 110 mm, 70 km/h

vehicle:
  parameters: manchester_vehicle1
  wheelset: solid
  flange: fixed

run:
  start_distance_m: 0
  distance_m: 99
