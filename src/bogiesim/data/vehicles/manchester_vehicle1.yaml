# The Manchester benchmark passenger vehicle 1: a car body on two bogies, four wheelsets.
# S. Iwnicki (ed.), "Manchester benchmarks for rail vehicle simulation", Vehicle System
# Dynamics 30(3-4) (1998) 295-313, doi:10.1080/00423119808969454.
#
# The original paper was not at hand: the values come from two public code transcriptions,
# [T1] and [T2], described in docs/references.md. Every value carries its source and confidence
# in the comment on its line:
#   src: where it comes from; conf: H (both transcriptions agree, or the value is widely
#   quoted), M (one transcription), L (unsure, possibly not in the original), est (not in any
#   source at hand: an estimate).
# Axes are the track frame of docs/architecture.md: x forward, y right (along the axle), z down;
# Ixx roll, Iyy pitch (the spin about the axle for a wheelset), Izz yaw, about the centre of mass.
# The sources give no axlebox mass: the wheelset's 1813 kg is taken to include its axleboxes
# (the benchmark's static check, (32000 + 2 x 2615 + 4 x 1813) kg g / 8 = 54.5 kN per wheel,
# uses exactly these masses; a cross-code comparison, UM vs ADAMS/Rail, reports 54.4 kN).
# Nominal gauge, wheel radius (0.46 m [T2], the contact benchmark's 460 mm) and the profiles are
# scenario settings (`profiles:`), not repeated here.

name: manchester_vehicle1
topology: two_bogie_vehicle
description: >-
  Manchester benchmark passenger vehicle 1 (Iwnicki 1998): car body 32 t on two bogies at
  19 m, wheelbase 2.56 m.

bogie_spacing_mm: 19000          # src: [T1], [T2] bogie centre spacing 19.0 m (semi 9.5 m); conf: H
wheelbase_mm: 2560               # src: [T1], [T2] bogie wheelbase 2.56 m; conf: H

carbody:
  mass_kg: 32000                 # src: [T1] + [T2]; conf: H
  Ixx_kgm2: 56800                # src: [T2] (roll); conf: M
  Iyy_kgm2: 1970000              # src: [T1] + [T2] (pitch); conf: H
  Izz_kgm2: 1970000              # src: [T2] (yaw); conf: M
  cg_height_m: 1.8               # src: [T2] carbody CoG height above rail; conf: M

frame:                           # one bogie frame
  mass_kg: 2615                  # src: [T1] + [T2]; conf: H
  Ixx_kgm2: 1722                 # src: [T2] (roll); conf: M
  Iyy_kgm2: 1476                 # src: [T1] + [T2] (pitch); conf: H
  Izz_kgm2: 3067                 # src: [T2] (yaw); conf: M
  cg_height_m: 0.6               # src: [T2] bogie frame CoG height; conf: M

wheelset:                        # one wheelset, axleboxes included (see the header)
  mass_kg: 1813                  # src: [T1] + [T2]; conf: H
  Ixx_kgm2: 1120                 # src: [T2] (roll); conf: M
  Iyy_kgm2: 112                  # src: [T2] (spin about the axle); conf: M
  Izz_kgm2: 1120                 # src: [T2] (yaw); conf: M
  cg_height_m: 0.46              # src: axle height = wheel radius 0.46 m [T2]; conf: H

primary:                         # per axlebox, 8 per vehicle, axlebox - bogie frame
  Kx_kN_per_m: 31391             # src: [T2]; conf: M
  Ky_kN_per_m: 3884              # src: [T2]; conf: M
  Kz_kN_per_m: 1220              # src: [T2] 1220 (T1 uses 1200; 1220 is the commonly quoted value); conf: M
  Cx_kNs_per_m: 15               # src: [T2] only, possibly added by T2; conf: L
  Cy_kNs_per_m: 2                # src: [T2] only, possibly added by T2; conf: L
  Cz_kNs_per_m: 4                # src: [T1] + [T2]; conf: H
  semi_spacing_m: 1.0            # src: [T2] primary spring lateral semi-spacing; conf: M
  height_m: 0.46                 # src: [T2] primary suspension height = axle height; conf: M

secondary:                       # per bogie side, 4 per vehicle, bogie frame - car body
  Kx_kN_per_m: 160               # src: [T2]; conf: M
  Ky_kN_per_m: 160               # src: [T2]; conf: M
  Kz_kN_per_m: 430               # src: [T1] + [T2]; conf: H
  Cy_kNs_per_m: 32               # src: [T2]; conf: M
  Cz_kNs_per_m: 20               # src: [T1] + [T2]; conf: H
  # longitudinal damper Cx = 0 in [T2] (conf M): the secondary has none
  semi_spacing_m: 1.0            # src: [T2] secondary spring lateral semi-spacing; conf: M
  height_m: 0.8275               # src: implied by [T2] (H2 = 1.8 - 0.8275); conf: L
  anti_roll_kNm_per_rad: 940     # src: [T2] anti-roll bar, per bogie; conf: M
  # [T2] also lists a "secondary bending/rotational stiffness" K2b = 10.5 kN m/rad of unclear
  # meaning (conf L); it is left out.
  yaw_damper:                    # one per bogie side, longitudinal, frame - car body
    damping_kNs_per_m: 200       # src: not in the source; the estimate of passenger_bogie_tables12_manchester (1e5..1e6 N s/m is the usual order); conf: est
    blow_off_kN: 10              # src: not in the source; estimate (force at which the relief valve limits the damper force); conf: est
    semi_spacing_m: 1.3          # src: not in the source; estimate (dampers outside the frame side beams); conf: est
  bump_stop:                     # lateral, one per bogie, frame - car body, symmetric force table
    clearance_mm: 25             # src: [T2] clearance before contact; conf: M
    displacement_mm: [25, 30, 35, 40, 45, 50, 55, 60, 65]    # src: [T2] force table; conf: M
    force_N: [0, 600, 1760, 3730, 6870, 11580, 17170, 29200, 230000]  # src: [T2] force table; conf: M
    height_m: 0.65               # src: [T2] lateral bump-stop height; conf: L
