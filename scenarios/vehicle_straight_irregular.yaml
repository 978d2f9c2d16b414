# The Manchester benchmark passenger vehicle 1 (a car body on two bogies) on 250 m of straight
# track with random irregularities: lateral alignment and vertical level drawn from the ERRI
# B176 low-level spectrum (ORE B176, 1989; docs/dynamics.md) over the wavelengths of EN 13848-1
# D1 and D2 (3 to 70 m), seed 1 (standard deviations 1.4 mm lateral, 1.9 mm vertical). At
# 100 km/h the run lasts 7.9 s: the car body's lateral and vertical accelerations (ride) and the
# wheel forces of a well-kept passenger track. The realisation is written into the result file.
type: run
description: Manchester vehicle 1 on straight track, ERRI B176 low-level irregularities, 100 km/h

vehicle:
  parameters: manchester_vehicle1
  wheelset: solid
  flange: fixed

track:
  - {type: tangent, length_m: 250}

irregularities:
  spectrum: erri_b176_low
  seed: 1
  wavelength_min_m: 3
  wavelength_max_m: 70

run:
  speed_kmh: 100
  start_distance_m: 15         # the trailing wheelset 4 m into the track
  distance_m: 220              # the leading wheelset stops 4 m before its end
  # DOPRI5, not the default BS23: on irregular track the step is limited by the roughness of
  # the linearly interpolated irregularities, not by stability, and BS23 took 1.24 times
  # DOPRI5's right-hand-side calls here (docs/dynamics.md, "Why the steps are what they are")
  solver: {method: DOPRI5}
