# motobs diagnose, lateral plant causes (observer/discovery/causes_lateral.py): rider_lean and
# tyre_lateral_grip. Masses, CoM, spin inertias and tyre profiles are NOT here: they come from the bike
# file the observer uses (configs/observer.yaml thesis_observer.bike), so the check and the observer
# share one parameter set.

bike_from: observer.yaml              # configs/ file whose thesis_observer.bike names the bike file

rider_lean:
  # Quasi-steady cornering samples used (the balance of eq. 4.8 holds in a steady turn only)
  lowpass_hz: 1.0                     # ay, az, yaw rate, roll, wheel and crank speeds (zero phase): removes the
                                      # suspension and engine content; the balance is a ~0.5 s quantity
  min_speed_mps: 8.0                  # below this the observer's roll and the yaw rate are poor
  max_roll_rate_radps: 0.3            # |d roll / dt| (low-passed): steady lean, not a flick. Lap riding is rarely
                                      # steady: a 2-lap nutts_like log has 0.8 s of training cornering at 0.1 rad/s,
                                      # 3.5 s at 0.3; the fitted hang-off is the same to 0.0005 m/rad (seeds 6-8)
  max_abs_ax_mps2: 8.0                # the hardest braking (pitch, load transfer) leaves the steady-turn case;
                                      # lap riding is at |a_x| > 4 m/s^2 two thirds of the time
  min_az_mps2: 5.0                    # the ratio a_y / a_z needs a sound a_z
  min_abs_roll_rad: 0.15              # cornering only: near upright the log's roll reference IS a_y/a_z (noise on
                                      # both sides of the regression); the hang-off is a slope, carried by lean
  min_cornering_s: 1.5                # training cornering samples needed (|roll| > min_abs_roll_rad, steady)
  score_rate_hz: 2.0                  # GLR on samples thinned to this rate (1 Hz low-pass: ~0.5 s correlation)
  min_glr: 9.0                        # 3 sigma on chi2(1)
  # Smallest hang-off worth reporting. Clean simulated laps (nutts_like, 20 seeds, session 2) give
  # -0.0007 .. -0.0052 m/rad with the gyroscopic couple in the balance (-0.0137 .. -0.0143 without it);
  # 0.01 m/rad is 1 cm of CoM shift at 1 rad (57 deg), a fifth of a mild 0.05 m/rad hang-off.
  practical_m_per_rad: 0.01
  roll_bins: 8                        # evidence: A_y binned against roll
  # roll: "log" = steady-turn reference atan(-v psi'/g) + atan(ay/az) from the log (camber = roll);
  # "observer" = the observer's roll and camber estimates. log: the observer's slow roll anchor carries its
  # start-up memory into the first (training) lap (clean seeds: train -0.007..-0.010 vs held +0.000..+0.005
  # m/rad; the log reference gives both laps within 0.002 m/rad)
  roll_source: log

tyre_lateral_grip:
  # 5.4.1 on the observer: the tyre's lateral-force scale (firmware_sim's tyre_lateral_grip: Fy x scale, friction,
  # slip and camber stiffness) re-fitted by golden section on the weighted, nominal-normalised training-lap
  # innovations of these channels (observer_provider rerun). Steering and both suspensions are the thesis's
  # weighted error (Fig. 5.16); the yaw and roll rates are where a front/rear force imbalance first shows in the
  # observer (2-lap seed 5, front 0.9 planted, training RMS at 0.9 / nominal: wz 0.86, wx 0.87, fork 0.41,
  # swing arm 0.72, steer 0.93; clean seed 1: every channel's minimum at 1.0 +- 0.05)
  channels:
    steer_stroke_mm: 1.0
    fork_mm: 0.5
    rear_stroke_mm: 0.5
    wz_radps: 1.0
    wx_radps: 0.5
  # Searched as a grip LOSS (scale lo..1): on lap data a loss of one tyre and a gain of the other shift the
  # understeer balance alike (front 0.9 planted: training error 3.14 at front 0.9, 2.86 at rear 1.1, normalised
  # sum of 5 channels) and are not separable; the loss is the common fault (cold, worn, wrong pressure)
  lo: 0.6
  tol: 0.01                           # bracket width at the end (scale units); 0.25 |s - 1| is the tolerance asked
  passes: 10                          # golden-section iterations per wheel (0.4 -> 0.01 needs 8)
  practical: 0.05                     # |scale - 1| worth reporting (clean laps: minimum within 0.05 of 1)
  # samples in the error: cornering only (|observer roll| above this), where lateral grip acts; 0 = whole laps
  # (then a front brake_gain 0.9 log also gave a significant front grip 0.925 as its second finding: braking
  # zones' fork and pitch errors, which a grip scale partly absorbs)
  min_abs_roll_rad: 0.3
  # a grip scale must also lower the held-out cornering error by this fraction: a front brake_gain 0.9 log
  # (2-lap seed 5) fits front grip 0.945 with -4.3 % (trail braking's fork and pitch errors); the planted front
  # grip 0.9 gives -28 %
  min_heldout_gain: 0.10
