# Observer parameters (thesis 4.11-4.13, 4.6): wheel-speed Kalman filter, rate-gyro steering
# correction, rider-CoM estimation, innovation monitoring. Units in the key names.
# Bike masses, geometry and tyre profiles are NOT here: they come from configs/bikes/ and the .tir
# files (one authority per number).

wheel_speed_kf:
  rate_hz: 800.0                 # thesis 4.9: fixed 800 Hz step
  # Process noise (continuous white-noise spectral densities), x = [speed, accel bias].
  # q_accel: error of the model's longitudinal acceleration that is not a slow bias (bumps, gear
  # changes, throttle map): 0.05 m^2/s^3 -> speed random walk of 0.22 m/s after 1 s open loop.
  # Estimate; the thesis gives no Q. Chosen so the filter follows a 1 g transient in ~0.1 s
  # without following wheel-speed pulse noise.
  q_accel_m2ps3: 0.05
  # q_bias: how fast the drag/rolling/engine-map error changes: 0.02 m^2/s^5 -> bias random walk
  # of 0.45 m/s^2 after 10 s (aerodynamic drag varies ~3 m/s^2 over a lap's speed range, 4.5.5;
  # an error of 15 % of it changes at this rate). Estimate.
  q_bias_m2ps5: 0.02
  # Measurement noise of omega * R_roll, m/s. Wheel-speed pulses: 6/rev front, 4/rev rear
  # (ch. 6.6.5); at 800 Hz the period-based speed quantises to a few 0.01 m/s at racing speed, and
  # the rolling radius changes with load and camber by ~2-3 mm in 300 (~1 %); 0.1 m/s front and
  # 0.15 m/s rear (fewer pulses, bigger radius change) cover both at ~20 m/s. Estimate.
  sigma_front_mps: 0.10
  sigma_rear_mps: 0.15
  # Slip-dependent inflation: sigma_slip = |v| (k_slip |kappa_model| + k_accel |a| / g).
  # k_slip 0.5: the model's kappa is trusted to 50 % (tyre Cx uncertain, ch. 5 tuning moved
  # parameters by up to +-50 %). k_accel: unmodelled slip per g of longitudinal acceleration, 0.02
  # (a sport tyre reaches its Fx peak at kappa ~0.1 near mu ~1.2, so ~0.02 of linear-region
  # slip per 0.2 g of error; front acts in braking only; rear in both).
  k_slip: 0.5
  k_accel_front: 0.02
  k_accel_rear: 0.02
  # Innovation gate: a wheel whose NIS exceeds chi2 (1 dof) at this tail probability is rejected
  # for the step (spinning or locking wheel). 1e-4 -> NIS gate 15.1: a consistent filter rejects
  # one good sample in 10^4 (12 s at 800 Hz).
  gate_probability: 0.0001
  # After this many consecutive rejections the wheel is accepted again (re-lock): 0.25 s, longer
  # than a TC/ABS slip event is allowed to last (Fig. 4.40 events are resolved within ~0.3-1.5 s;
  # the filter coasts on the model meanwhile and the other wheel).
  max_reject_steps: 200
  gravity_mps2: 9.81
  # Pulse wheel-speed sensors (6.6.5-6.6.6): the channel is the mean speed over the last pulse
  # period, held until the next edge. Held (repeated) values are not new measurements; a new one
  # is ~half a period old and is brought forward with the estimated acceleration.
  pulse_sensor:
    pulses_per_rev_front: 6      # six front disc bolts (6.6.5)
    pulses_per_rev_rear: 4       # four rear disc bolts (6.6.6)
    skip_held_samples: true
    # Lag cap: at 0.05 s the front wheel turns at ~10 rad/s (3 m/s), the TC/ABS minimum speed;
    # below it the pulse timing is too coarse for the correction to mean anything.
    max_lag_s: 0.05
  initial_speed_sigma_mps: 2.0
  initial_bias_sigma_mps2: 1.0

steering_correction:
  # Rate-gyro errors drive the steering torque (4.12, Fig. 4.36):
  #   T = g1 e_x - g2 e_z - g3 sin(roll) e_y + k_roll (roll_ref - roll)   (signs: gyro_correction.py)
  # The thesis gives no values, only g1 > g2, g3 (w2, w3 carry engine vibration, Fig. 4.16).
  # Estimates from the steering torque scale of ch. 7: a 0 -> 50 deg roll step at 20 m/s needs
  # a few N m steady and ~10-20 N m transient; a roll-rate error of 0.1 rad/s then asks for 2 N m,
  # a tenth of the transient, so the correction follows without dominating the rider input.
  # Tuned on simulated laps (thesis_observer.steering scales all by speed / 25 m/s; 1 lap, seed 1:
  # g1 20-200, k_roll 150-2500 tried; higher gains follow the simulated rider's +-50 N m better but
  # excite the model's wobble below ~20 m/s): the model must follow a rider who applies up to ~50 N m,
  # so the loop is stiffer than the rider's own roll PID (configs/rider.yaml kp 60, kd 12); g2, g3
  # stay low (engine vibration, 4.12).
  g1_nm_s_per_rad: 60.0
  g2_nm_s_per_rad: 5.0
  g3_nm_s_per_rad: 5.0
  # Roll channel (C row 8): gain on the roll-error estimate E (thesis_observer.steering).
  k_roll_nm_per_rad: 600.0
  # Low-pass on e_y, e_z: 10 ms (16 Hz) keeps weave (<= 5.3 Hz) and wobble (~9-10 Hz, ch. 7) and
  # attenuates the engine lines (half order >= 25 Hz above 3,000 rpm; 211 Hz at 12,670 rpm).
  lowpass_tau_s: 0.010
  # Rider steering torque range: the simulated rider uses up to ~50 N m at 45 m/s; limit 100 N m.
  max_torque_nm: 100.0

rider_com:
  # a'_y = -k q9 (ISO): the thesis's surrogate a'_y = 1.9 q9 (4.6), fitted on the 'good' data of its
  # rider. The simulated rider (firmware_sim, without the rider_lean effect) does not hang off: 0.
  # Set 1.9 for the thesis's data (or let motobs diagnose fit rider_lean).
  surrogate_ay_gain_mps2_per_rad: 0.0
  gravity_mps2: 9.81
  # |A_y| limit: a hanging-off rider moves body A's CoM by at most ~0.25 m (80 kg rider moved
  # 0.5 m within a ~190 kg body A); anything beyond is a sensor error, not a rider.
  max_offset_m: 0.30
  # a_z floor in eq. 4.11 (avoid dividing by ~0 over crests): 0.3 g.
  min_az_mps2: 3.0
  usability:
    lowpass_tau_s: 0.10          # rider movement is slow (seconds); 1.6 Hz
    vibration_tau_s: 0.25        # the thesis's DFT window (Fig. 4.18: 0.25 s)
    mismatch_tau_s: 1.0          # low-frequency error (4.6), averaged over ~1 s
    slow_tau_s: 2.0              # "continuously less than 9.81 ... for long periods"
    # Vibration RMS limits above the lowpass: road noise on a well-mounted IMU is ~0.5-1 m/s^2;
    # the bad sections of Fig. 4.17 were several times the +-3 m/s^2 signal range. Estimates.
    hf_rms_max_y_mps2: 2.0
    hf_rms_max_z_mps2: 3.0
    ay_abs_max_mps2: 4.0         # expected +-3 m/s^2 (4.6) plus margin
    az_slow_min_mps2: 8.8        # 0.9 g: a_z >= g in any turn; below for 2 s only on long crests
    mismatch_rms_max_y_mps2: 1.5 # against the surrogate (about half the expected a_y range)
    mismatch_rms_max_z_mps2: 2.0
    hold_s: 1.0                  # must pass all tests this long before being trusted again

measurement:
  # Measurement noise of the C-matrix rows other than the wheel speeds (sensor + modelling),
  # used for their innovation variances. Estimates: fork and rear sensors resolve 0.002 mm (16 bit
  # over 150/75 mm, ch. 6.6.7-8), so the model error dominates: 1 mm (fork) and 0.002 rad
  # (swing-arm, ~1 mm at the rear stroke sensor); gyros 0.02 rad/s (noise + vibration after
  # averaging 1600 -> 800 Hz, 6.6.4); roll reference 0.02 rad (steady-turn approximation).
  sigma_fork_m: 0.001
  sigma_swingarm_rad: 0.002
  sigma_gyro_radps: 0.02
  sigma_roll_rad: 0.02
  # Rear stroke sensor triangle at full extension (6.6.8, Fig. 6.22): A = 241, B = 485, C = 370 mm.
  # shortens_on_compression: the figure is missing from the text; with the sensor shortening, its
  # 75 mm stroke turns the swing-arm by 12.7 deg, which at the CBR600RR's ~0.58 m axle radius is
  # ~130 mm of wheel travel (published rear travel 130 mm); lengthening would give 11.8 deg.
  rear_stroke:
    a_m: 0.241
    b_m: 0.485
    c_m: 0.370
    shortens_on_compression: true

innovations:
  alpha: 0.05                    # two-sided chi-square bounds at 95 %
  window: 800                    # 1 s trailing window for the running mean NIS

thesis_observer:
  # The assembled observer core (observer/estimator/thesis_observer.py; daemon core name "thesis").
  bike: bikes/cbr600rr.yaml      # the model's parameter set (relative to configs/)
  # Below this speed slips and wheel-to-road ratios are held at their low-speed forms (tyre_law V_MIN).
  min_speed_mps: 0.5
  # Clutch and gear (the log has no clutch channel): thesis_observer._clutch_gear compares the logged
  # rpm with u6 x each gear's overall ratio (model u6 and the logged rear wheel speed; while braking,
  # brake pressure above clutch_braking_bar, the logged wheel only). Engaged in the gear that matches
  # within clutch_tolerance; out after the engaged gear's ratio has been left for clutch_disengage_s;
  # in again after one gear has matched for clutch_engage_s. Out: the engine runs free at the logged
  # rpm and no drive reaches the wheel.
  # Session 3 (A7): the single-tick 12 % test on the logged (calculated, 6.6.3) gear let the model drive
  # the rear wheel with the down-shift blip (30 % throttle with the clutch pulled): up to +1000 N Fx and
  # +-400 N Fz rear; those windows (6 % of the time) held 75-83 % of the Fz rear MSE on seeds 1-3.
  # 0.03: with the clutch in, |e| of the matching gear is < 0.005 for 90 % and < 0.023 for 99.9 % of the
  # time (slip and pulse timing); 0.01 s rides over the pulse-timed rpm's transitional value at a
  # clutchless up-shift; 0.04 s is longer than a blip takes to sweep a +-3 % band (~15 ms).
  # clutch_braking_bar 1.0: the brake sensors' zero is clean (0-100 bar, 16 bit, 6.6.10); the rider
  # down-shifts only while braking (firmware_sim Shifter). Without it (model u6 always counted) the
  # engaged model's u6 followed the free engine: 2.88 / 2.94 % instead of 2.49 / 2.56 % below.
  # Seeds 1-3 (3 laps): Fz rear 4.94 / 5.49 -> 2.49 / 2.56 % (mean / worst), speed 0.051 -> 0.026 m/s.
  clutch_tolerance: 0.03
  clutch_engage_s: 0.04
  clutch_disengage_s: 0.01
  clutch_braking_bar: 1.0
  # A lost tick repeats the prediction; more than this many at once (a long bus dropout) are not
  # caught up, the model just continues (0.1 s).
  max_catch_up_ticks: 80
  # Rows u5, u6 beyond the speed: after the KF has corrected v (and scaled the spins with it), what
  # remains of a wheel's innovation is the model's slip error; each new pulse-sensor value moves the
  # model's spin by this fraction of it (rear: ~56 new values/s at 30 m/s, so ~0.2 s time constant;
  # the tyre's own slip dynamics are faster, so the correction only removes the slow error).
  # 0 (off): on a wheel that slips without the bike decelerating accordingly (sensor fault, or data
  # the model cannot explain) the correction drives the model's tyre into the same slip and the
  # braking force with it; the thesis corrects only the speed (4.12).
  wheel_spin_gain: 0.0
  divergence:
    # A model state beyond these (outside the scheduled tables' +-60 deg roll, a steer no rider uses,
    # a speed no bike reaches) restarts the observer from the measurements on the next tick.
    max_roll_deg: 65.0
    max_steer_deg: 45.0
    max_speed_mps: 120.0
  suspension_correction:
    # Rows q1, q2 of C: nu = measured - model stroke corrects (q, u) as a second-order observer
    # (q += 2 zeta w dt nu, u += w^2 dt nu, w = 2 pi bandwidth). The bandwidth stays below the
    # suspension modes (pitch and heave 1.5-3 Hz, wheel hop 10-15 Hz): a tight correction would
    # make the model's suspension rigid and its sprung mass bounce on the tyres (found on simulated
    # launches: rear tyre lifting at 5 Hz with 0.4/tick gains). So it removes slow errors (sag, preload,
    # damper curves) and the model's own suspension carries the dynamics. Estimates.
    # 0.5 Hz before the steer row (q11) existed; with it and the steer at 8 Hz, on seeds 1-3 (3 laps):
    # 2 Hz Fz front 4.6-4.9 %, rear 5.1-5.9 %; 3 Hz 4.0-4.3 %, 4.8-5.7 % (1.5 Hz: 5.4 %, 6.1 % on seed 1).
    # No rear lift-off on the simulated laps (observer_resets 0).
    # Session 2 (with the steer torque state and the gated roll anchor), seed 1, one bandwidth for both:
    # 2 / 3 / 4 / 6 / 8 / 12 / 20 Hz -> Fz front 5.6 / 4.9 / 4.4 / 3.8 / 3.4 / 3.0 / 2.8 %, Fy front 13.1 /
    # 12.5 / 11.9 / 11.3 / 10.9 / 10.4 / 10.0 %, Fz rear 5.9 / 5.7 / 5.5 / 5.4 / 5.5 / 5.5 / 5.8 %. So the
    # rows get their own: the fork (precise to 0.002 mm, 6.6.7) at 20 Hz, which makes the model's fork
    # follow the sensor through pitch and heave while the front tyre's own deflection (q3, wheel hop on
    # the tyre) stays free; the rear at 8 Hz (higher, the sprung mass starts to bounce on the rear tyre:
    # Fz rear worse). Seeds 1-3 with 20 / 8: Fz front 2.7-2.8 %, rear 4.5-5.5 %, Fy front 10.3-10.4 %.
    # But a stiff correction on the whole innovation also takes a stroke-SENSOR offset into the model's
    # state (a 5 mm fork offset left 0.9 mm in the innovation at 20 Hz, 1.4 mm at 6 Hz, ~2.5 mm at 3 Hz;
    # discovery fits offsets from the innovation, 1 mm resolution) and a locked front wheel on the
    # synthetic log diverged. Hence two bands: bandwidth_hz (both rows; bandwidth_rear_hz may differ)
    # on the innovation nu, plus the dynamic bandwidths on nu - lowpass(nu, offset_tau_s) only: a
    # constant offset settles as with 3 Hz (and stays in the innovation), the 2-20 Hz stroke motion
    # is followed as with the dynamic bandwidth. The slow pole of the pair is ~offset_tau x (fast/slow
    # gain ratio, ~40 for 20/3 Hz): offset_tau 2 s left a 5 mm fork offset still mostly in the state
    # after 6 s (innovation 1.1 mm); 0.05 / 0.1 / 0.25 s -> 2.1 / 2.3 / 2.6 mm in the innovation and, on
    # seed 1, Fz front 3.3 / 3.1 / 2.9 %, Fy front 11.0 / 10.7 / 10.5 %, Fz rear 5.5 % (2 s: 2.8 %, 10.4 %).
    bandwidth_hz: 3.0
    bandwidth_rear_hz: 3.0
    dynamic_bandwidth_hz: 20.0
    dynamic_bandwidth_rear_hz: 8.0
    offset_tau_s: 0.25
    damping_ratio: 1.0
    # Innovation variance of the rows: sensor sigma (measurement, above) plus the model's own stroke
    # error at this bandwidth (estimates, to be checked by the NIS: 3 mm fork, 0.005 rad swing-arm).
    model_sigma_fork_m: 0.003
    model_sigma_swingarm_rad: 0.005
  state_correction:
    # Direct corrections of the lateral states (the Kalman form's K (y - C x), 4.12) on top of the
    # steering torque: u9 += roll_rate_gain e_x (gyro w1 row), u10 += yaw_rate_gain e_psi (w2, w3 rows as
    # a yaw rate), and (q9, u9) by the roll-error estimate E as a second-order correction at
    # roll_bandwidth_hz. Without them the torque loop alone needs gains that make the model's wobble
    # unstable (found on simulated data). Per-tick gains: 0.02 is a 16 Hz first-order bandwidth on the
    # rates (gyro noise 0.01 rad/s passes to the model at ~0.02 x that per tick). Estimates. (A per-tick
    # gain g is a first-order pole at g/dt: 0.02 -> 16 rad/s, 2.5 Hz.)
    roll_rate_gain: 0.02
    yaw_rate_gain: 0.1               # 0.02 before the steer row (q11); 0.1 with it (seeds 1-2)
    roll_bandwidth_hz: 1.0
    roll_damping_ratio: 1.0
  steer_correction:
    # Row q11 (not in the thesis's C, but its bike logged the steering-damper potentiometer, 6.6.9):
    # nu = steer from the stroke (configs/sensors.yaml steering geometry) - model steer corrects
    # (q11, u11) as the suspension rows do. Without it the model's steer is ~30 % wrong on simulated
    # laps (the rider's +-50 N m with a 4 Hz shake is more than the gyro-error torque follows), and
    # with it the front slip angle and Fy. Bandwidth above the weave (<= 5.3 Hz) and below the
    # wobble (~9-10 Hz) would fight the model's own steering modes least. Tried on seed 1 (suspension
    # 2 Hz, yaw-rate gain 0.1): 5 Hz Fy front 19 %; 8 Hz Fz front 4.9 %, Fy front 16.6 %; 10 Hz 5.1 %,
    # 16.1 %; 11 Hz 5.5 %, 15.9 %; 15 Hz 7.7 %, 17 %; 30 Hz 23 %, 41 % (the correction then drives the
    # front's wobble). Damping ratio 0.7-1.5 changes little.
    # Session 2: the steer row is now mainly a steering-TORQUE observer (the rider's torque is the
    # unknown input, 4.12): with the state correction alone the model's steering torque at 45-60 deg
    # of lean was -7 N m against the simulated rider's -36 N m, and the missing reaction of that torque
    # on frame A was made up by the roll/q9 corrections (w1 innovation -0.09 rad/s in every long turn).
    # The state correction stays, softer (2 Hz), for the fast part.
    enabled: true
    bandwidth_hz: 2.0
    # Proportional steering torque on the steer error (N m/rad, before the speed scaling of
    # thesis_observer.steering). Alone (session 1, seed 1): 1000 / 4000 / 20000 -> Fy front 16.4 / 15.9 /
    # 15.6 %. With the integral below: 5000 (seeds 1-3 with 2 Hz: Fy front 12.4 %; 0 with 8 Hz: 13.3 %).
    torque_gain_nm_per_rad: 5000.0
    # The rider's torque as a random-walk disturbance state: T_d += k_i nu dt (N m per rad s), added
    # to the steering torque after the speed scaling (a torque is a torque). Closed loop with the 2 Hz
    # state correction: the estimated torque matches the simulated rider's mean in long turns
    # (-40.7 vs -36.4 N m at 45-60 deg lean; the model needs its own bit more). Tried on seed 1:
    # 2000 / 20000 / 100000 -> Fy front 15.0 / 12.2 / 12.2 %, steer error 0.122 / 0.110 / 0.078 deg.
    torque_integral_nm_per_rad_s: 100000.0
    torque_integral_limit_nm: 100.0       # the rider's range (steering_correction.max_torque_nm)
    # Per-tick gain of a steer-RATE row (the differenced stroke, ~0.02 rad/s resolution): u11 +=
    # rate_gain (rate_meas - u11). Tried on seed 1 (8 Hz, no torque): 0.05 -> Fz front 4.3 -> 5.4 %,
    # Fy front 15.1 %; 0.2 -> Fz front 14 %, Fy front 24 %: off.
    rate_gain: 0.0
    damping_ratio: 1.0
  attitude:
    # Roll of the attitude filter phi' = w1 - mu w3 (thesis_observer 2c), pulled towards the roll
    # reference with this time constant: the reference is unbiased but ~10 deg rms wrong in transients
    # on simulated laps; the gyro integral drifts by < 1 deg/min with the model's pitch error. The
    # roll-error estimate E = phi_att - roll drives the k_roll channel and the q9/u9 correction.
    # Session 2: the anchor acts only where the steady-turn relation is right (steady roll, moderate
    # lean): in roll-in/out the reference lags the roll by degrees and at 45-60 deg it is off by up to
    # +-2 deg (no wheel-gyroscopic or CoM-radius term), and an ungated 20 s anchor averaged that into
    # a 0.75 deg under-lean in every long turn. Gated, 5 s: each straight re-anchors the gyro
    # integral, so a gyro bias of 0.001 rad/s costs ~0.3 deg over a 5 s corner. Offline on seeds 1-3
    # (logged gyros, truth roll): ungated 20 s 0.45-0.47 deg rms; ungated 60 s 0.10-0.13 (but
    # 3.4 deg per 0.001 rad/s of bias); gated 5 s / 0.05 rad/s / 20 deg 0.19-0.23 deg.
    roll_anchor_tau_s: 5.0
    anchor_max_roll_rate_radps: 0.05      # |w1 - mu w3| below this (steady roll)
    anchor_max_roll_deg: 20.0             # |roll| below this
  lateral_velocity:
    # Lateral velocity from the accelerometers (thesis_observer._lateral_velocity_step; not in the
    # thesis, whose C has no accelerometer row): the IMU's lateral specific force, turned into the
    # heading frame with the model's roll and pitch, integrated to the IMU point's lateral velocity and
    # carried to the rear contact by the gyros and the swing-arm rate. Nothing else measures the
    # lateral velocity, which sets both slip angles. Used only while the accelerometers are judged
    # usable (rider_com usability, 4.6); otherwise off (the model alone, as the thesis).
    # The integral z drifts (the roll error x g, noise): it is pulled to the model's own value with
    # anchor_tau_s, and the model is corrected by gain_per_tick x (z - model) high-passed with
    # highpass_tau_s, so at low frequency the model's tyre-force balance stays in charge and a constant
    # accelerometer error (bias, a rider's hang-off) has no lasting effect. Checked offline on seed 1
    # (observer's own roll, pitch and rates): the kinematic rear slip velocity against the truth's after
    # a 0.3 Hz high-pass 0.024 m/s rms, the model's 0.062 (1 Hz: 0.016 against 0.048); the heading's
    # rate must include the frame pitch rate (psi' = w_hz + mu' sin(phi); with w_hz alone: 0.12).
    # Seeds 1-3, 3 laps (with the clutch judgment above, before clutch_braking_bar), worst seed, gain / taus:
    #   off               Fy front 10.5 %, Fy rear 6.7 %, slip rear 0.191 deg, roll 0.28, Fz rear 2.9 %
    #   0.03 / 0.3 s      8.5 %, 5.4 %, 0.154 deg, 0.29 deg, 3.1 %
    #   0.03 / 0.5 s      8.1 %, 5.0 %, 0.150 deg, 0.31 deg, 3.2 %
    #   0.05 / 0.3 s      7.9 %, 5.0 %, 0.145 deg, 0.31 deg, 3.2 %
    #   0.05 / 0.5 s      7.6 %, 4.7 %, 0.140 deg, 0.34 deg, 3.3 %
    #   0.08 / 0.3 s      7.3 %, 4.7 %, 0.137 deg, 0.35 deg, 3.3 %
    #   0.2 / 1 s         14 % (too stiff: the model's lateral velocity then follows the drift)
    # With clutch_braking_bar: 0.03 / 0.3 s Fy front 8.6 %, Fz rear 2.7 %; 0.04 / 0.3 s 8.3 %, 2.8 %.
    # 0.03 / 0.3 s: on the fast tests' synthetic log (accelerometers of a point-mass lean, not of a bike
    # on its tyre profiles) the larger gains move the model's mean tyre load by 9-11 %.
    # attitude_roll: true would take the attitude filter's roll for the gravity projection (same
    # results on seeds 1-3).
    enabled: true
    gain_per_tick: 0.03
    anchor_tau_s: 0.3
    highpass_tau_s: 0.3
  steering:
    # Steering torque (4.12) = steering_correction (g1 e_x - g2 e_z - g3 sin(roll) e_y + k_roll E)
    # + ki_roll integral(E) + ki_yaw integral(-e_psi), where E = phi_att - roll is the roll-error
    # estimate of the attitude filter (attitude, above). (Before it, E was a 1 s complementary filter
    # of the integrated roll-rate error and the roll-reference error, whose ~10 deg transient errors
    # it passed on: 4.5 deg roll RMSE; roll_error_tau_s is no longer used by the kernel and is kept
    # only so that older configs load.) The proportional gains are the scale of the simulated rider's
    # roll PID (configs/rider.yaml: kp 60 N m/rad, kd 12 N m s/rad, ki 5), which the bike is known to
    # tolerate; the integral removes the steady steering torque of a turn from E.
    roll_error_tau_s: 1.0
    # The total torque is scaled by clip(v / gain_reference_speed_mps, range): the roll response to
    # steering torque stiffens with speed (wheel gyroscopic moments), so the same gains that hold the
    # model at 45 m/s would excite its wobble at 20 m/s (found on simulated data: g1 250 N m s/rad is
    # unstable at 20 m/s unscaled, 120 too slow at 45 m/s).
    gain_reference_speed_mps: 25.0
    gain_factor_range: [0.3, 2.0]
    ki_yaw_nm_per_rad: 0.0
    ki_roll_nm_per_rad_s: 100.0
    integral_limit_nm: 30.0
    # roll reference low-pass (the steady-turn relation is wrong in transients): 0.1 s
    roll_reference_tau_s: 0.10
    # no roll reference below this speed (the steady-turn relation divides by nothing useful)
    roll_reference_min_speed_mps: 5.0
  rider_com:
    # Eq. 4.11 T_y is taken at the combined CoM's position along the wheelbase and Z its height
    # above the road: both from the bike file (masses and mass centres at the reference pose).
    # When the accelerometers are unusable, the surrogate a'_y (rider_com above) is taken as the
    # hang-off part only and the bike's own lean against the resultant from the tyre profiles
    # (a_y = -a_z T_y / Z, i.e. A_y = 0 in eq. 4.11) is added: with a surrogate gain of 0 the rider
    # sits on the centre plane. (The thesis's 1.9 m/s^2/rad was fitted to its rider's data.)
    surrogate_adds_tyre_lean: true
  tyre_outputs:
    # camber thrust (Fy at zero slip angle) is re-evaluated every this many ticks (5 ms, the
    # OBS_TYRE frame rate): an extra MF call per wheel.
    camber_thrust_every_ticks: 4
  position:
    # x_m, y_m of the estimate: ground position of this point of A (reference pose coordinates,
    # rear contact at the origin, [x, z] m): the material point of A on the rear contact in the
    # reference pose, the point the simulator's truth x_m, y_m refer to (firmware_sim/plant.py).
    point_a_m: [0.0, 0.0]
    # GPS antenna on A ([x, z] m): as installed (configs/sensors.yaml gps.antenna_a_m, tail unit).
    gps_antenna_a_m: [-0.35, 0.95]
    # ENU origin of x_m, y_m: the track's GPS origin (configs/tracks/*.yaml gps_origin).
    origin_track: tracks/nutts_like.yaml
  gps_correction:
    # The thesis integrates position and yaw open loop (Fig. 4.37 shows the drift). With enabled:
    # false the GPS only sets the initial position and heading (first course over > 0.5 m at
    # speed). Enabled: every fix pulls the antenna point by position_gain of the error and turns
    # yaw by yaw_gain of the course error (GPS noise 0.4 m, walk 0.8 m: a gain of 0.05 per 10 Hz fix
    # is a 2 s time constant that averages the white part).
    enabled: true
    position_gain: 0.05
    yaw_gain: 0.05
    min_speed_mps: 5.0
    # Age of a fix when it is logged (receiver solution + transfer, "lagged" GPS of 6.6.12): compared
    # with the antenna's position that long ago (v x latency back along the ground velocity). Estimate,
    # as installed; the simulator's GPS model uses 0.10 s (configs/sensors.yaml gps.latency_s).
    latency_s: 0.10
