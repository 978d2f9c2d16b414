# One passenger bogie: bodies from the study (paper Tables 1-2), suspension from the
# Manchester benchmark passenger vehicle 1 (Iwnicki 1998, VSD 30(3-4) 295-313).
#
# Every value carries its source and confidence in the comment on its line:
#   src: where it comes from; conf: H (two sources agree / widely quoted), M (one source),
#   L (unsure, possibly not in the original), est (not in any source at hand: an estimate).
# "paper" = Mikhailov et al., Symmetry 13 (2021) 1955, doi:10.3390/sym13101955 (Section 3, Tables 1-2);
# [T1], [T2] = the two public transcriptions of Iwnicki (1998) described in
# docs/references.md (Iwnicki, Vehicle System Dynamics 30 (1998) 295-313; the original paper was not at hand).
# Axes are the track frame of docs/architecture.md: x forward, y right (along the axle), z down;
# Ixx roll, Iyy pitch (the spin about the axle for a wheelset), Izz yaw, about the centre of mass.
# The Manchester vehicle's own masses (frame 2615 kg, wheelset 1813 kg) differ from the paper's;
# the paper's Tables 1-2 win for the bodies (issue 5). The car-body share carried by this bogie
# is derived by the loader: 2 x axle_load_t - (frame + 2 wheelsets + 4 axleboxes).
# Nominal gauge (paper Table 1: track 1435 mm), wheel radius (0.46 m, [T2]) and the S1002
# profile are scenario settings (`profiles:`), not repeated here.

name: passenger_bogie_tables12_manchester
topology: single_bogie
description: >-
  Passenger bogie of the PKS/TKS study (paper Tables 1-2) on the Manchester benchmark
  vehicle 1 suspension (Iwnicki 1998).

axle_load_t: 13.8                # src: paper Table 1 "weight per a wheelset"; conf: H
wheelbase_mm: 2560               # src: paper Table 1; also [T1], [T2] 2.56 m; conf: H
axle_length_mm: 2000             # src: paper Table 2 "axle length lw"; conf: H

wheelset:
  mass_kg: 1500                  # src: paper Table 2 mw; conf: H
  Ixx_kgm2: 830                  # src: paper Table 2 I_Wx (roll); conf: H
  Iyy_kgm2: 140                  # src: paper Table 2 I_Wz = 140, the spin about the axle (the paper's z is the axle; here y); conf: H
  Izz_kgm2: 830                  # src: paper Table 2 I_Wy (yaw); conf: H
  cg_height_m: 0.46              # src: axle height = wheel radius 0.46 m [T2]; conf: H

frame:
  mass_kg: 2660                  # src: paper Table 2 mB; conf: H
  Ixx_kgm2: 1790                 # src: paper Table 2 I_Bx (roll); conf: H
  Iyy_kgm2: 1520                 # src: paper Table 2 I_By (pitch); conf: H
  Izz_kgm2: 3250                 # src: paper Table 2 I_Bz (yaw); conf: H
  cg_height_m: 0.6               # src: [T2] bogie frame CoG height; conf: M

axlebox:
  mass_kg: 175                   # src: paper Table 2 mA; conf: H
  Ixx_kgm2: 3.50                 # src: paper Table 2 I_Ax; axis mapping as printed (x/y/z), not stated in the paper; conf: M
  Iyy_kgm2: 8.55                 # src: paper Table 2 I_Ay; conf: M
  Izz_kgm2: 8.55                 # src: paper Table 2 I_Az; conf: M
  cg_height_m: 0.46              # src: on the axle centre line (axle height 0.46 m [T2]); conf: M

carbody:
  cg_height_m: 1.8               # src: [T2] carbody CoG height above rail; conf: M

primary:                         # per axlebox, 4 per bogie, axlebox - bogie frame
  Kx_kN_per_m: 31391             # src: [T2]; conf: M
  Ky_kN_per_m: 3884              # src: [T2]; conf: M
  Kz_kN_per_m: 1220              # src: [T2] 1220 (T1 uses 1200; 1220 is the commonly quoted value); conf: M
  Cx_kNs_per_m: 15               # src: [T2] only, possibly added by T2; conf: L
  Cy_kNs_per_m: 2                # src: [T2] only, possibly added by T2; conf: L
  Cz_kNs_per_m: 4                # src: [T1] + [T2]; conf: H
  semi_spacing_m: 1.0            # src: [T2] primary spring lateral semi-spacing; conf: M
  height_m: 0.46                 # src: [T2] primary suspension height = axle height; conf: M

secondary:                       # per bogie side, 2 per bogie, bogie frame - car body
  Kx_kN_per_m: 160               # src: [T2]; conf: M
  Ky_kN_per_m: 160               # src: [T2]; conf: M
  Kz_kN_per_m: 430               # src: [T1] + [T2]; conf: H
  Cy_kNs_per_m: 32               # src: [T2]; conf: M
  Cz_kNs_per_m: 20               # src: [T1] + [T2]; conf: H
  semi_spacing_m: 1.0            # src: [T2] secondary spring lateral semi-spacing; conf: M
  height_m: 0.8275               # src: implied by [T2] (H2 = 1.8 - 0.8275); conf: L
  anti_roll_kNm_per_rad: 940     # src: [T2] anti-roll bar, per bogie; conf: M
  # [T2] also lists a "secondary bending/rotational stiffness" K2b = 10.5 kN m/rad of unclear
  # meaning (conf L); it is left out.
  yaw_damper:                    # one per side, longitudinal, frame - car body
    damping_kNs_per_m: 200       # src: not in the source; an estimate of the order used for passenger bogie yaw dampers (1e5..1e6 N s/m); conf: est
    blow_off_kN: 10              # src: not in the source; estimate (force at which the relief valve limits the damper force); conf: est
    semi_spacing_m: 1.3          # src: not in the source; estimate (dampers outside the frame side beams); conf: est
  bump_stop:                     # lateral, frame - car body, symmetric force table
    clearance_mm: 25             # src: [T2] clearance before contact; conf: M
    displacement_mm: [25, 30, 35, 40, 45, 50, 55, 60, 65]    # src: [T2] force table; conf: M
    force_N: [0, 600, 1760, 3730, 6870, 11580, 17170, 29200, 230000]  # src: [T2] force table; conf: M
    height_m: 0.65               # src: [T2] lateral bump-stop height; conf: L
