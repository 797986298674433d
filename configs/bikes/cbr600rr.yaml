# 2004 Honda CBR600RR with rider: the bike of the thesis (ch. 4-7), as one consistent parameter set.
#
# Sources, in order of precedence:
#   [T]   the thesis (seed), section / table named per value
#   [H]   Honda's published 2003-04 CBR600RR specification (wheelbase 1,390 mm, caster 24.0 deg,
#         trail 95 mm, fork travel 120 mm, rear wheel travel 130 mm, 86 kW at 13,000 rpm)
#   [S]   Sharp, Evangelou & Limebeer 2004 GSX-R1000 set (../../../shared/reference/
#         sharp2004_gsxr1000_tumftm.txt), global layout rebuilt by tools/sharp2004_layout.py:
#         249.2 kg, wheelbase 1.410 m, loads 1172.6 / 1272.2 N, lumped A = frame + rider 198.81 kg
#   [E]   estimate, with the reason given
# Scaling Sharp -> CBR600RR: lengths x 1.390/1.410 = 0.9858 (wheelbase ratio), mass of A from the
# thesis's 270 kg total, inertias of A x (219.6/198.81) x 0.9858^2 = 1.0735 (I ~ m L^2).
#
# Reference pose (configs/bikes/README.md): the static pose with rider, upright, rear contact at the
# origin, main frame level. Static loads 49.5 % front [E: thesis Table 4.8 lap means Ffwz 1149.6 N,
# Frwz 1526.9 N are 43 % front; the mean drag 330.9 N (Table 4.8) acting ~0.7 m up unloads the front by
# ~165 N over a lap whose mean acceleration is zero, giving ~49-50 % static], i.e. 1311.1 N / 1337.6 N.
# The suspension preloads below are set so that this pose is the static equilibrium
# Tyre radial stiffness from the thesis (Tables 4.7 and 4.8: lap-mean |Fz| / lap-mean |q| = 1149.6 N / 5 mm
# front, 1526.9 N / 8 mm rear, i.e. ~230 and ~191 kN/m for Fz = k q; Sharp's 130 / 141 kN/m gave wheel hop at
# 12 Hz against the thesis's 17.4 Hz, 7.8). The bike (frame, suspension, sag, preloads) is unchanged by it: it
# sits 2.5 mm higher at the rear axle and 4.4 mm at the front, so the whole layout below (every frame-fixed
# point, centre of mass and the caster) is the Sharp-stiffness layout rotated nose-up by 1.368 mrad about the
# rear axle and lifted 2.483 mm (frame axes = level in this pose; inertia tensors not re-rotated: 1.4 mrad
# changes ixz by < 0.01 kg m^2). Mechanical trail 97.4 mm ([H] 95 mm at the softer tyres' ride height).
# (tests/forces/test_static_state.py checks wheel loads, sag and pitch).
name: cbr600rr
environment:
  gravity_mps2: 9.81                 # [T] 4.10 (g is u_in[20])
reference_pose:
  tyre_defl_front_m: 0.005700        # static load 1311.1 N / 230 kN/m (tyres.front)
  tyre_defl_rear_m: 0.007003         # static load 1337.6 N / 191 kN/m (tyres.rear)
geometry:
  rear_axle: [0.0, 0.313397]         # [T] 5: unloaded radius 0.3204 m - static deflection 0.007003 m
  swingarm_pivot_P: [0.579569, 0.392925]  # [E] swing-arm length 0.585 m ([H] press data for the 2003 RR's
                                     # long swing-arm) at q2_ref = 0.135 rad ([T] Table 4.7: lap-mean q2 0.137 rad)
  steering_axis_point_H: [1.150476, 0.754057]  # on the axis through the ground 95 mm ahead of the front contact
                                     # ([H] trail 95 mm), at the steering-head height of [S] (0.749 m); then
                                     # rotated with the layout (header): trail 97.4 mm
  caster_deg: 24.0784                # [H] 24.0 deg ([S] also 24.0) + the 1.368 mrad layout rotation (header)
  front_axle: [1.390023, 0.2975]     # [H] wheelbase 1.390 m; [T] radius 0.3032 - deflection 0.005700;
                                     # fork offset to the axis then 32.4 mm ([S] 26.6 mm)
  front_axle_travel_limit_Q: [1.355344, 0.375103]  # axle at full compression: 0.085 m up the slide
                                     # (q1_ref = 0.120 travel [H] - 0.035 static sag [E: race sag 30-35 mm])
  aero_centre_R: [0.74944, 0.723509] # [E] the thesis fitted Cl and the centre of pressure (7.2) but does not
                                     # publish them: mid-wheelbase, at the tucked rider's back/fairing height
  imu: [1.249248, 0.0, 0.864192] # [E] headlight/instrument bracket on the main frame ([T] 6.6.4)
bodies:
  main_frame_A:                      # frame, engine, fuel, bodywork and rider
    mass_kg: 219.6                   # [T] 4.5.5: 270 kg bike + rider, minus the five bodies below
    com: [0.674565, 0.593050]        # x: sets 49.5 % static front load (header); z: [S] A height 0.5744 x 0.9858
                                     # + 0.0234 (the thesis's rear tyre is 23.4 mm larger in radius than [S])
    inertia: {ixx: 23.51, iyy: 36.42, izz: 18.33, ixz: 6.16}   # [S] A (frame + rider lower + upper body,
                                     # parallel axes) 21.898, 33.927, 17.079, 5.741 x 1.0735
  swingarm_B:
    mass_kg: 8.0                     # [S] (includes sprocket and caliper carrier as Sharp lumps them)
    com: [0.206913, 0.341789]        # [S] fraction 0.643 of the way from pivot to axle, on the P-axle line
    inertia: {ixx: 0.02, iyy: 0.290, izz: 0.290, ixz: 0.0}     # [S] 0.02, 0.259, 0.259; iyy, izz x (0.585/0.5527)^2
  fork_lower_C:
    mass_kg: 6.5                     # [S] lower fork (sliders, calipers, axle)
    com: [1.320666, 0.452707]        # [S] 0.17 m up the slide from the axle (Sharp: 0.169 m)
    inertia: {ixx: 0.2653, iyy: 0.25, izz: 0.1247, ixz: 0.0780}  # [S] tensor in caster axes turned to ISO
  steering_F:
    mass_kg: 9.3                     # [S] upper fork, yokes, bars
    com: [1.157731, 0.786867]        # [S] (+7.3 mm, +32.8 mm) from the steering head point
    inertia: {ixx: 0.4388, iyy: 0.40, izz: 0.1912, ixz: 0.1375}  # [S] tensor in caster axes turned to ISO
  rear_wheel_D:
    mass_kg: 14.7                    # [S]
    spin_inertia_kgm2: 0.638         # [T] 4.5.5 (= [S])
    diametral_inertia_kgm2: 0.383    # [S]
  front_wheel_G:
    mass_kg: 11.9                    # [S]
    spin_inertia_kgm2: 0.484         # [T] 4.5.5 (= [S])
    diametral_inertia_kgm2: 0.27     # [S]
tyres:
  front:
    tir: ../tyres/dunlop_d211_front_tuned.tir   # [T] Table 5.5 tuned set (initial: dunlop_d211_front_initial.tir)
    radius_m: 0.3032                 # [T] 5: circumference 1905 mm
    crown_radius_m: 0.06             # [S] rc_FW (120/70 section, same as [S])
    vertical_stiffness_npm: 230000.0 # [T] Tables 4.7/4.8: 1149.6 N / 0.005 m (header; [S] c_z_FW 130 kN/m)
    vertical_damping_nspm: 800.0     # [S] d_z_FW
    linear:                          # observer.model.linear_tyre (analysis only): slopes of the tuned .tir's
                                     # MF 6.2 (observer.tyre.mf62_scalar) at the static 1311 N, 20 m/s, zero slip
      cornering_stiffness_per_rad: 41.31     # |Kya| / Fz
      camber_stiffness_per_rad: 0.906        # -dFy/dgamma / Fz (camber thrust towards the lean)
      longitudinal_stiffness: 20.47          # Kxk / Fz
      relaxation_length_m: 0.339             # sigma_y
  rear:
    tir: ../tyres/dunlop_d211_rear_tuned.tir    # [T] tuned set (initial: dunlop_d211_rear_initial.tir)
    radius_m: 0.3204                 # [T] 5: circumference 2013 mm
    crown_radius_m: 0.09             # [S] rc_RW 0.095 for a 190/50, x 180/190 for the thesis's 180/55
    vertical_stiffness_npm: 191000.0 # [T] Tables 4.7/4.8: 1526.9 N / 0.008 m (header; [S] c_z_RW 141 kN/m)
    vertical_damping_nspm: 800.0     # [S] d_z_RW
    linear:                          # as the front, at the static 1338 N
      cornering_stiffness_per_rad: 26.12
      camber_stiffness_per_rad: 0.752
      longitudinal_stiffness: 25.20
      relaxation_length_m: 0.175

# ---- force modules (observer/forces, issue 5) ---------------------------------------------------
front_suspension:                    # [T] 4.5.1; both fork legs together; stroke from full extension
  spring:
    travel_m: 0.120                  # [H] fork travel
    rate_npm: 19000.0                # [E] 2 x 9.5 N/mm, a usual race rate for a 600 with an ~85 kg rider
                                     # ([S] 17 kN/m for its 249 kg)
    preload_m: 0.01936               # static axial load (1311.1 - 18.4 kg x g) cos 24 deg = 1032.9 N at the
                                     # 35 mm static sag: 1032.9 / 19000 - 0.035
    topout_rate_npm: 40000.0         # [E] internal top-out spring, last 8 mm: at full extension it takes
    topout_length_m: 0.008           # 320 N of the 368 N main-spring preload force, so the fork still tops out
    bump_rate_npm: 150000.0          # [E] hydraulic lock / bump rubber from 105 mm ([T] 4.9: "increasing the
    bump_progression_npm2: 1.0e+7     # spring rates greatly"; Fig. 4.8 non-linearity); 4.5 kN at 120 mm
    bump_onset_m: 0.105
    stop_rate_npm: 2.0e+6             # [E] end stops; sqrt(k/m_unsprung 18.4 kg) = 330 rad/s, well inside 800 Hz
  damping:                           # [E] digressive race fork curve, both legs; low-speed slopes 900 N s/m
                                     # compression (zeta 0.31) and 1500 N s/m rebound (0.52) for k = 19 kN/m and
                                     # ~110 kg of sprung mass along the fork ([S] 101 / 433 N s/m)
    speed_mps: [-3.0, -1.0, -0.5, -0.25, -0.1, -0.05, 0.0, 0.05, 0.1, 0.25, 0.5, 1.0, 3.0]   # + = rebound
    force_n:   [-1000.0, -480.0, -310.0, -190.0, -90.0, -45.0, 0.0, 75.0, 150.0, 300.0, 470.0, 720.0, 1400.0]

rear_suspension:                     # [T] 4.5.1, 6.6.8 (Unit Pro-Link)
  q2_full_extension_rad: 0.188328    # [H] 130 mm wheel travel: 30 mm static sag [E: race rider sag] above
                                     # q2_ref on the 0.585 m arm -> full extension 0.18696, full bump -0.03636 rad;
                                     # + 1.368 mrad: q2 is measured from the frame axes, rotated with the layout (header)
  linkage:                           # [E] points relative to P, main-frame axes [x, z], at q2_ref (rotated 1.368 mrad
                                     # with the layout, header). Honda does not
                                     # publish the linkage and Fig. 6.23 is missing: chosen (tools: least squares
                                     # over a rocker/tie-rod layout) for a typical Pro-Link progression, lever
                                     # ratio 0.395 at full extension -> 0.434 static -> 0.545 at full bump, shock
                                     # stroke 61.4 mm for 130 mm of wheel travel, 300 mm eye-to-eye at full extension
    shock_top_S: [-0.15674, 0.10049]   # on the swing-arm (Unit Pro-Link: shock top on the arm)
    rocker_pivot_R0: [-0.24924, -0.11934]   # on the swing-arm's lower bracket
    rocker_tie_J: [-0.25139, -0.07704]      # rocker end of the tie rod
    rocker_shock_K: [-0.33052, -0.12865]    # shock lower eye
    tie_frame_T: [-0.06009, -0.15378]       # tie rod's frame end (206 mm rod)
  spring:                            # at the shock; stroke = shock compression from full extension
    travel_m: 0.0614                 # shock stroke the linkage gives for the 130 mm wheel travel
    rate_npm: 95000.0                # [E] 9.5 N/mm race shock spring (wheel rate 95 kN/m x 0.434^2 = 17.9 kN/m)
    preload_m: 0.014835              # static swing-arm torque 662.5 N m (rear load 1337.6 N) / dL/dq2 0.2539 m
                                     # = 2609 N at the 12.64 mm static shock stroke: 2609 / 95000 - 0.01264 = 0.014823;
                                     # 0.014835 zeroes du2/dt of the full model at the reference pose (the layout
                                     # rotation of the header moves 0.7 N of load to the rear)
    topout_rate_npm: 50000.0         # [E] internal top-out spring, last 5 mm of shock extension
    topout_length_m: 0.005
    bump_rate_npm: 300000.0          # [E] bump rubber over the last 11.4 mm of shock stroke ([T] Fig. 4.8)
    bump_progression_npm2: 2.0e+7
    bump_onset_m: 0.050
    stop_rate_npm: 3.0e+6             # [E] end stops; at the wheel x 0.3 -> ~0.9 MN/m on ~23 kg unsprung
  damping:                           # [E] digressive race shock curve at the shock: low-speed 4800 N s/m
                                     # compression, 8000 rebound (zeta 0.30 / 0.50 of 16.1 kN s/m critical at
                                     # the shock for the 17.9 kN/m wheel rate and ~130 kg sprung mass)
    speed_mps: [-3.0, -1.0, -0.5, -0.25, -0.1, -0.05, -0.025, 0.0, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 3.0]
    force_n:   [-3300.0, -1700.0, -1200.0, -800.0, -420.0, -240.0, -120.0, 0.0, 200.0, 400.0, 720.0, 1350.0,
                2000.0, 2900.0, 5500.0]
  stroke_sensor:                     # [T] 6.6.8 / Fig. 6.22, measured at full extension
    a_mm: 241.0
    b_mm: 485.0
    c_mm: 370.0

drivetrain:                          # [T] Table 6.1 ("Drive | Driven" teeth), 6.6.3
  primary_drive_driven: [36, 76]            # 2.111
  gears_drive_driven: [[12, 32], [16, 31], [18, 29], [22, 31], [23, 29], [24, 28]]   # 2.667 1.938 1.611 1.409 1.261 1.167
  final_drive_driven: [14, 42]              # 3.000 (the thesis's race gearing)
  efficiency: 0.92                   # [E] chain + gearbox on positive torque only; the closed-throttle torque
                                     # was fitted on the 4th-gear coast-down and already includes the losses
  rolling_radius_front_m: 0.30001    # [T] 4.5.5: Ks_f = -11.11 = -1/R^2 -> effective rolling radius
  rolling_radius_rear_m: 0.31591     # [T] 4.5.5: Ks_r = -10.02 = -1/R^2
  chain:
    pitch_m: 0.015875                # [E] 525 chain, 5/8 in pitch (pitch radii 35.7 / 106.2 mm for 14 / 42 teeth)
    gearbox_sprocket_centre_from_pivot: [0.06499, 0.01009]   # [E] countershaft 65 mm ahead of, 10 mm above P
                                     # (frame axes, rotated 1.368 mrad with the layout, header)

engine:                              # [T] 4.7; crankshaft torque
  wide_open:                         # [E] shape of a 599 cc four through Honda's 86 kW at 13,000 rpm [H] and a
                                     # 66 N m peak near 11,000 rpm; the thesis's dyno table (Fig. 4.20) is not published
    rpm:       [4000, 5000, 6000, 7000, 8000, 9000, 10000, 11000, 12000, 13000, 14000, 15000, 15500]
    torque_nm: [36.0, 40.0, 44.0, 48.0, 52.5, 57.0, 62.0, 66.0, 65.5, 63.2, 58.5, 51.0, 47.0]
  closed_throttle:                   # [T] 4.7: linear in rpm between the WOT table's ends, fitted there to the
                                     # 4th-gear coast-down; values [E] (not published): motoring friction +
                                     # pumping of a 600 four, FMEP ~1.5 bar at 4,000 -> ~4 bar at 15,500 rpm
    rpm: [4000, 15500]
    torque_nm: [-7.0, -19.0]
  part_throttle:                     # [T] 4.7 / Fig. 4.21: typical torque fraction vs throttle (OptimumG); [E] values
    throttle:        [0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80, 0.90, 1.00]
    torque_fraction: [0.0, 0.18, 0.34, 0.57, 0.72, 0.82, 0.89, 0.94, 0.97, 0.985, 0.995, 1.0]
  limiter_rpm: 14500                 # [T] 4.7 footnote / 6.7: the limiter began to act at the 14,000 rpm maximum
  idle_rpm: 1300                     # [E] typical idle
  crank_inertia_kgm2: 0.010          # [E] crank (~0.0068) + alternator rotor (~0.003) at crank speed ([T] 4.5.3)
  crank_spins_forward: true          # [E] conventional in-line four: crank turns with the wheels

brakes:                              # [T] 6.6.10: torque = constant x pressure; constants [E] from hardware:
  front_nm_per_bar: 37.0             # twin 310 mm discs, 4-piston radial calipers (~1.51e-3 m^2 per side), pad
                                     # mu 0.45, effective radius 0.135 m: 18.4 N m/bar per disc (1 g ~ 21 bar)
  rear_nm_per_bar: 9.0               # 220 mm disc, single 38 mm piston, mu 0.4, radius 0.095 m: 8.6 N m/bar
  hold_speed_radps: 2.0              # [E] sign ramp near standstill; 37 x 30 bar / 2 / 0.484 = 1150 1/s < 2/dt

aero:                                # [T] 4.5.5
  air_density_kgpm3: 1.235           # [T] 10 C, 1004 mbar
  cda_m2: 0.4078                     # [T] eq. 4.6
  cla_m2: 0.05                       # [E] lift area: the thesis fitted Cl (7.2) but does not publish it; small
                                     # positive lift as usual for a faired sport bike (Table 4.8 mean Flift 6.1 N)
  mechanical_drag:                   # [T] eq. 4.7: Fr = -0.7857 v - 51.2 N, 10 % front / 90 % rear wheel torque
    linear_nspm: 0.7857
    constant_n: 51.2
    front_share: 0.1
  coast_down_fit:                    # [T] eq. 4.2 freewheel coast-down a = p v^2 + q v + r
    p_per_m: -932.95e-6
    q_per_s: -2.91e-3
    r_mps2: -189.67e-3
  wheel_inertia_drag:                # [T] 4.5.5 Ks I a shear; see observer/forces/aero.py for why it is applied
    enabled: true
    ks_front_per_m2: -11.11
    ks_rear_per_m2: -10.02
  standstill_speed_mps: 0.5          # [E] sign ramp of the constant drag term near standstill

steering:                            # linear steering damper between F and A (part of u_in[19] Tsteer)
  damper_nms_per_rad: 30.0           # [E] the thesis bike has one (6.6.9: the steer sensor sits on it), value not
                                     # given; race setting, "suitably adjusted" (thesis literature review, ch. 2: wobble is stabilised by the steering damper).
                                     # Was 16: with the tuned D211 front (.tir: Kya/Fz 41/rad, sigma_y 0.34 m) and the
                                     # trail-only Mz of 5.2.10 the wobble (~17 Hz) was unstable from 20 m/s (Re +0.2 1/s
                                     # upright, +4.2 at 50 deg roll: the 7.4.2 roll step diverged); 25 makes it just
                                     # stable (zeta 0.02 at 20 m/s, 50 deg), 30 gives margin (observer.analysis.modes,
                                     # motobs analyze rootlocus); [S] stock GSX-R1000 6.944

rider:                               # [T] 4.6
  surrogate_ay_gain_mps2_per_rad: 1.9   # [T] a'_y = 1.9 q9
  max_offset_m: 0.25                 # [E] hanging-off limit of A's mass centre
