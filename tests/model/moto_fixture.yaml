# TEST FIXTURE ONLY (tests/model): a sport-bike-like parameter set for exercising the 11-DOF model with
# every body massive and torus tyre crowns. Rounded from the Sharp 2004 GSX-R1000 set
# (../../../shared/reference/sharp2004_gsxr1000_tumftm.txt: wheel radii, crown radii rc_FW 0.06 and
# rc_RW 0.095, swing-arm pivot, masses and inertias; shifted to the rear contact point); caster, trail
# and fork offset chosen as typical sport-bike values (24 deg, ~95 mm, ~28 mm). Not the CBR600RR.
name: moto_fixture
environment:
  gravity_mps2: 9.81
reference_pose:
  tyre_defl_front_m: 0.0
  tyre_defl_rear_m: 0.0
geometry:
  swingarm_pivot_P: [0.549, 0.361]       # Sharp axis_swingarm, shifted
  rear_axle: [0.0, 0.297]                # r_RW = 0.297
  steering_axis_point_H: [1.1615, 0.749] # Sharp steering_head height; axis meets ground at x = 1.495
  caster_deg: 24.0                       # typical sport bike
  front_axle: [1.40, 0.282]              # r_FW = 0.282, wheelbase 1.40 m
  front_axle_travel_limit_Q: [1.3634, 0.3642]   # 90 mm of fork extension in the reference pose
  aero_centre_R: [0.75, 0.75]            # estimate
  imu: [0.70, 0.0, 0.55]                 # estimate
bodies:
  main_frame_A:                          # Sharp frame + rider lower and upper body, lumped (estimate)
    mass_kg: 198.8
    com: [0.62, 0.62]
    inertia: {ixx: 15.0, iyy: 30.0, izz: 18.0, ixz: -3.0}
  swingarm_B:                            # Sharp m_swingarm, T_swingarm
    mass_kg: 8.0
    com: [0.196, 0.311]
    inertia: {ixx: 0.02, iyy: 0.259, izz: 0.259, ixz: 0.0}
  fork_lower_C:                          # Sharp m_lower_fork, T_lower_fork
    mass_kg: 6.5
    com: [1.385, 0.31]
    inertia: {ixx: 0.3, iyy: 0.25, izz: 0.09, ixz: 0.0}
  steering_F:                            # Sharp m_upper_fork, T_upper_fork
    mass_kg: 9.3
    com: [1.22, 0.65]
    inertia: {ixx: 0.5, iyy: 0.4, izz: 0.13, ixz: 0.0}
  rear_wheel_D:                          # Sharp m_RW, T_RW
    mass_kg: 14.7
    spin_inertia_kgm2: 0.638
    diametral_inertia_kgm2: 0.383
  front_wheel_G:                         # Sharp m_FW, T_FW
    mass_kg: 11.9
    spin_inertia_kgm2: 0.484
    diametral_inertia_kgm2: 0.27
tyres:
  front:
    radius_m: 0.282
    crown_radius_m: 0.06                 # Sharp rc_FW
    vertical_stiffness_npm: 1.5e+5       # estimate
    vertical_damping_nspm: 150.0         # estimate
    linear: {cornering_stiffness_per_rad: 12.0, camber_stiffness_per_rad: 1.0, longitudinal_stiffness: 15.0,
             relaxation_length_m: 0.1}   # typical motorcycle tyre values (estimates)
  rear:
    radius_m: 0.297
    crown_radius_m: 0.095                # Sharp rc_RW
    vertical_stiffness_npm: 1.9e+5
    vertical_damping_nspm: 200.0
    linear: {cornering_stiffness_per_rad: 11.0, camber_stiffness_per_rad: 0.9, longitudinal_stiffness: 15.0,
             relaxation_length_m: 0.15}
