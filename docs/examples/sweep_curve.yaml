# A sweep of the R = 250 m curve (README.md, "Sweeps"): speed x flange design, 6 cases.
#   python -m bogiesim sweep docs/examples/sweep_curve.yaml --out out/sweep_curve
#   python -m bogiesim sweep --out out/sweep_curve --plot flange_contact_share \
#       --x run.speed_kmh --y vehicle.flange
base: ../../scenarios/curve_R250.yaml      # relative to this file
vary:
  run.speed_kmh: [50, 70, 90]
  vehicle.flange: [fixed, free]            # TKS, PKS
cases:
  - {id: R400_70kmh, "track[2].radius_m": 400, run.speed_kmh: 70}   # quote keys with [ ]
metrics: [max_Y_Q, min_nadal_margin, max_abs_aoa_rad, flange_contact_share,
          mean_running_resistance_N, mean_flange_friction_power_W, mean_tgamma_N]
