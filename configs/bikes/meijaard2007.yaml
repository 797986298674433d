# Whipple bicycle benchmark, Meijaard, Papadopoulos, Ruina & Schwab (2007), Proc. R. Soc. A 463,
# Table 1; numbers as in ../../../shared/reference/meijaard2007_benchmark.md.
# Mapping to the 11-DOF model: benchmark rear frame B -> main frame A, front frame H -> steering F,
# wheels R, F -> D, G. Swing-arm and fork lower are massless and their coordinates locked (q1, q2);
# knife-edge wheels (crown radius 0). The rigid, non-slipping wheels are approached by the linear tyre
# (observer/model/linear_tyre.py) with large vertical and slip stiffnesses and no relaxation: the
# rolling constraints become stiff dampers whose limit is the benchmark (the tyre DOFs q3, q4 stay free).
# Axes: the benchmark uses z down, y right; converted here to ISO (z up, y left): z -> -z,
# and the inertia product I_xz changes sign.
name: meijaard2007
environment:
  gravity_mps2: 9.81                 # Table 1
reference_pose:
  tyre_defl_front_m: 0.0
  tyre_defl_rear_m: 0.0
locked_coordinates: [1, 2]           # benchmark: no suspension
geometry:
  swingarm_pivot_P: [0.45, 0.35]     # arbitrary (massless, locked swing-arm); not a benchmark value
  rear_axle: [0.0, 0.3]              # rR = 0.3 m
  steering_axis_point_H: [1.10, 0.0] # axis meets the ground at w + c = 1.02 + 0.08
  caster_deg: 18.0                   # lambda = pi/10
  front_axle: [1.02, 0.35]           # w = 1.02 m, rF = 0.35 m
  aero_centre_R: [0.3, 0.9]          # no aero in the benchmark; put at the rear-frame CoM
  imu: [0.3, 0.0, 0.9]               # not part of the benchmark
bodies:
  main_frame_A:                      # benchmark rear body and frame B (with rider)
    mass_kg: 85.0
    com: [0.3, 0.9]                  # (0.3, -0.9) z-down
    inertia: {ixx: 9.2, iyy: 11.0, izz: 2.8, ixz: -2.4}   # Ixz = 2.4 z-down -> -2.4 z-up
  swingarm_B:                        # not in the benchmark: massless, locked
    mass_kg: 0.0
    com: [0.2, 0.33]
    inertia: {ixx: 0.0, iyy: 0.0, izz: 0.0, ixz: 0.0}
  fork_lower_C:                      # not in the benchmark: massless, locked
    mass_kg: 0.0
    com: [1.02, 0.35]
    inertia: {ixx: 0.0, iyy: 0.0, izz: 0.0, ixz: 0.0}
  steering_F:                        # benchmark front frame H (fork and handlebar)
    mass_kg: 4.0
    com: [0.9, 0.7]                  # (0.9, -0.7) z-down
    inertia: {ixx: 0.05892, iyy: 0.06, izz: 0.00708, ixz: 0.00756}   # -0.00756 z-down
  rear_wheel_D:                      # benchmark rear wheel R
    mass_kg: 2.0
    spin_inertia_kgm2: 0.12
    diametral_inertia_kgm2: 0.0603
  front_wheel_G:                     # benchmark front wheel F
    mass_kg: 3.0
    spin_inertia_kgm2: 0.28
    diametral_inertia_kgm2: 0.1405
tyres:
  front:
    radius_m: 0.35                   # rF
    crown_radius_m: 0.0              # knife edge
    vertical_stiffness_npm: 1.0e+9    # estimate: rigid-wheel limit (0.6 um static deflection); the capsize
                                     # eigenvalue error is O(1/k_z): at 6 m/s 8.7 % at 1e7 N/m, 0.09 % at 1e9
    vertical_damping_nspm: 1.0e+3     # estimate: damps the stiff vertical tyre mode
    linear:                          # no-slip benchmark: large stiffness, short relaxation (estimates)
      cornering_stiffness_per_rad: 1.0e+4
      camber_stiffness_per_rad: 0.0  # knife edge: no camber thrust, rolling constraint only
      longitudinal_stiffness: 1.0e+4
      relaxation_length_m: 0.0
  rear:
    radius_m: 0.3                    # rR
    crown_radius_m: 0.0
    vertical_stiffness_npm: 1.0e+9    # as the front
    vertical_damping_nspm: 1.0e+3
    linear:
      cornering_stiffness_per_rad: 1.0e+4
      camber_stiffness_per_rad: 0.0
      longitudinal_stiffness: 1.0e+4
      relaxation_length_m: 0.0
