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
  # the natural cubic spline through the realisation's 5 cm samples, not the linear default:
  # the linear interpolant's slope jumps at every sample (V dz/ds enters the contact
  # velocities), the steps were limited by that roughness and the default BS23 took 1.24
  # times DOPRI5's calls; with the spline BS23 takes 43 760 calls against DOPRI5's 53 138
  # (linear: 191 405 and 153 938), and the spectrum in the band is the same to 3.4e-7
  # (docs/dynamics.md, "Track irregularities from a spectrum")
  interpolation: cubic

run:
  speed_kmh: 100
  start_distance_m: 15         # the trailing wheelset 4 m into the track
  distance_m: 220              # the leading wheelset stops 4 m before its end
