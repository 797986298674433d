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
  g1_nm_s_per_rad: 20.0
  g2_nm_s_per_rad: 5.0
  g3_nm_s_per_rad: 5.0
  # Roll channel (C row 8) against a roll reference: 1 deg of roll error -> 0.5 N m.
  k_roll_nm_per_rad: 30.0
  # Low-pass on e_y, e_z: 10 ms (16 Hz) keeps weave (<= 5.3 Hz) and wobble (~9-10 Hz, ch. 7) and
  # attenuates the engine lines (half order >= 25 Hz above 3,000 rpm; 211 Hz at 12,670 rpm).
  lowpass_tau_s: 0.010
  # Rider steering torque range is of order +-50 N m; the correction never exceeds this.
  max_torque_nm: 40.0

rider_com:
  # a'_y = -k q9 (ISO): the thesis's surrogate a'_y = 1.9 q9 (4.6), fitted on the 'good' data.
  surrogate_ay_gain_mps2_per_rad: 1.9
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
