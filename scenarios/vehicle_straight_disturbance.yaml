# The Manchester benchmark passenger vehicle 1 (a car body on two bogies) on 150 m of straight,
# perfect track, every wheelset started 3 mm off centre (the leading/trailing pair applies to
# each bogie): the full vehicle's counterpart of straight_disturbance.yaml, for `run` (the
# decay or growth of the disturbance) and for `stability` (eigenvalues, root locus, linear and
# nonlinear critical speed of the vehicle; docs/stability.md).
type: run
extends: straight_disturbance.yaml
description: Manchester vehicle 1 on straight track, wheelsets 3 mm off centre, 60 km/h

vehicle:
  parameters: manchester_vehicle1
  wheelset: solid
  flange: fixed

track:
  - {type: tangent, length_m: 150}

run:
  start_distance_m: 15         # the trailing wheelset 4 m into the track
  distance_m: 120
