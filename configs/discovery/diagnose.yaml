# motobs diagnose: nominal values the log-only checks compare against, and the decision thresholds.
# Loaded by observer/discovery/settings.py. Every number has its provenance; thresholds say why.
#
# The nominal block is what the observer's nominal model assumes. When the CBR600RR bike config
# (configs/bikes/cbr600rr.yaml, issue 5) provides the same quantity, settings.py prefers it.

nominal:
  gravity_mps2: 9.81                  # standard gravity (model input u_in[20], Table 4.9)
  # Rolling radii: "mf_effective" = the MF 6.2 effective rolling radius Re (Q_RE0, DREFF, BREFF, FREFF)
  # of the tyre files below at the static wheel loads, straight ahead (what a free-rolling wheel's
  # omega relates to road speed, Re = v / omega); a number instead sets it directly. The unloaded radii
  # are 0.3032 m and 0.3204 m (5.5: circumferences 1905 and 2013 mm); Re is 0.75 % and 1.2 % smaller.
  wheel_radius_front_m: mf_effective
  wheel_radius_rear_m: mf_effective
  tyre_front: dunlop_d211_front_initial.tir   # configs/tyres (Tables 5.1-5.2)
  tyre_rear: dunlop_d211_rear_initial.tir     # configs/tyres (Tables 5.3-5.4)
  front_load_fraction: 0.48           # estimate: static share of weight on the front (sports bike, rider crouched)
  wheel_pulses_front: 6               # Hall sensor on 6 front disc bolts (6.6.5)
  wheel_pulses_rear: 4                # Hall sensor on 4 rear disc bolts (6.6.6)
  crank_teeth: 12                     # crank trigger wheel (6.6.1)
  shaft_teeth: 28                     # 6th-gear wheel on the output shaft read by the speedo sensor (Table 6.1: 24/28)
  # pulse-timed speed lags the instantaneous speed: the period is measured over the last interval
  # (centre half an interval back) and held until the next pulse (another half interval on average)
  pulse_lag_periods: 1.0
  mass_kg: 270.0                      # bike and rider (4.5.5)
  wheel_inertia_front_kgm2: 0.484     # Y moment of inertia (4.5.5)
  wheel_inertia_rear_kgm2: 0.638      # Y moment of inertia (4.5.5)
  air_density_kgpm3: 1.235            # 10 C, 1004 mbar, the coast-down day (4.5.5)
  cda_m2: 0.4078                      # from the freewheel coast-down fit (4.5.5, eq. 4.6)
  mech_drag_n: 51.2                   # remaining drag Fr = -(0.7857 v + 51.2) N (eq. 4.7)
  mech_drag_n_per_mps: 0.7857         # (eq. 4.7)
  steer_stroke_straight_mm: 0.0       # steering-damper sensor zero is straight ahead (6.6.9)
  gps_latency_s: 0.10                 # GPS fix to logger ("lagged", 6.6.12); configs/sensors.yaml gps.latency_s (estimate)
  imu_internal_rate_hz: 1600.0        # IMU samples at 1600 Hz and averages to the output rate (6.6.4)

segments:
  straight_yaw_rate_radps: 0.03       # |GPS course rate| below this is a straight (a 30 m/s bike turning
                                      # at 0.03 rad/s has a 1 km radius)
  straight_min_s: 1.0                 # shortest straight piece used
  straight_min_speed_mps: 12.0        # below this the rider weaves and the GPS course is noisy
  steady_max_ax_mps2: 1.5             # |longitudinal acceleration| for steady riding (no drive/brake slip)
  brake_off_bar: 1.0                  # brake pressure below which the brakes are off
  coast_throttle_pct: 2.0             # throttle closed
  coast_min_s: 2.0                    # shortest coast-down piece used
  delay_min_rate_activity_per_s: 0.01 # channel timing is only estimated where d(ln speed)/dt has content
                                      # above 0.5 Hz of at least this rms (lap riding ~0.05 1/s; a smooth
                                      # coast-down ~0.002 1/s has nothing to align)

# Smallest effects worth reporting: below these a finding is not practically significant even if the
# bootstrap says the gain is real (sensor tolerances a careful engineer would accept).
practical:
  gyro_bias_radps: 0.004              # 0.23 deg/s: a MEMS rate gyro's turn-on bias is of this order
  wheel_radius_scale: 0.004           # 0.4 %: rolling radius varies by about this with pressure and wear
  delay_s: 0.004                      # 3 samples at 800 Hz; the pulse-lag model of the wheel channels is good
                                      # to ~2 ms (one rear pulse period is ~18 ms at 35 m/s)
  stroke_offset_mm: 0.3               # 0.2 % of the 150 mm fork sensor; about 0.25 deg of steer
  stroke_offset_observer_mm: 1.0      # offsets found from the observer's innovations (fork, rear stroke):
                                      # its fork innovation on clean simulated straights carries +0.1..+0.9 mm
                                      # of its own load-transfer error (clean seeds 202-210 fitted 0.40-0.58 mm),
                                      # so smaller offsets are below what the model can resolve
  cda_scale: 0.05                     # 5 % of CdA
  headwind_mps: 1.0
  order_snr: 3.0                      # order line amplitude over its off-order floor
  order_coverage: 0.5                 # share of windows where the line stands out

decision:
  min_confidence: 0.95                # lap-block bootstrap P(gain > 0)
  max_p_value: 0.05
  min_relative_gain: 0.02             # held-out RMSE must drop by at least 2 %
  n_boot: 2000
  split: alternate                    # alternate | first_k
  sectors_if_fewer_laps: 4            # with fewer than this many held-out laps, bootstrap blocks are
                                      # quarter-laps (still contiguous pieces of held-out laps)

# Physical-parameter causes re-fitted through observer re-runs (golden section, 5.4.1). tyre_lateral_grip
# is left out on purpose: with the present thesis observer (observer/estimator), clean simulated laps
# (nutts_like, seeds 5 and 101) refit the front grip scale to 0.70 with a 10-11 % held-out gain, and a
# planted 0.9 refits to 0.72: the observer's own structural error, larger than the effect, so the refit
# cannot tell a grip change from the nominal model's departure (issue 8 report). Put it back here when the
# observer's clean-lap steering and suspension innovations are unbiased. Headwind and rider_lean have no
# re-run key in the observer (its aero uses road speed; it estimates the rider offset itself, eq. 4.11).
# mass_offset is left out too: the observer's re-run can change only its load-transfer terms (mass ratio,
# CoM), not the scheduled model's mass matrix and static sag, so a planted +15 kg refits to -29.5 kg (the
# bracket edge, seed 6) and the added load shows instead as fork and rear stroke offsets (+2.0, +2.7 mm).
# brake_gain is left out too: the observer's front-wheel innovation under braking is zero at a front scale of
# ~0.93 on clean simulated laps (its model spins the front wheel down too fast), so a planted 0.9 refitted to
# 0.81-0.84; brake_gain is estimated from the braking force balance instead (causes_wheel.py).
# aero_drag is left out too (D1): with the present observer its golden-section CdA refit gives 1.05-1.12 with a
# significant held-out gain on clean simulated laps (seeds 206, 208, 213: 3 of 20 dirty); CdA, wind and mass are
# estimated from the log-only longitudinal force balance instead (causes_longitudinal.py).
observer_refits: []

# Log-only longitudinal force balance (observer/discovery/longitudinal.py; causes aero_drag, headwind,
# mass_offset, road_grade in causes_longitudinal.py). Sample selection: where the quasi-static engine map,
# the brake constants and the straight-running rolling radius hold.
longitudinal:
  bike: cbr600rr.yaml                 # configs/bikes: engine map, gearing, brakes, aero, masses (the nominal bike)
  min_speed_mps: 10.0                 # pulse-timed wheel speed is coarse below this
  max_lateral_accel_mps2: 3.5         # |v x GPS course rate|: ~20 deg of roll; beyond it the camber radius and
                                      # cornering drag change the balance
  include_braking: 0.0                # 0: brake-off samples only. Braking would separate a mass from a drag
                                      # (a < 0), but the front tyre's slip and a brake-gain error then read as
                                      # mass (brake_gain 0.9 log: +9.4 kg with the truth speed); drive at 1st-3rd
                                      # gear speeds separates them once the balance is unbiased (v^2 vs a)
  brake_rate_bar_per_s: 40.0          # pressure changing faster than this (2 Hz low-passed) is a transient ...
  brake_margin_s: 0.5                 # ... excluded with this margin (the 1 Hz residual filter smears ~0.5 s)
  brake_on_bar: 1.0                   # (include_braking 0: brake-off samples only)
  throttle_rate_per_s: 1.0            # throttle moving faster (0..1 per s, 2 Hz low-passed): blips, roll-on
  throttle_margin_s: 0.3
  throttle_closed: 0.02               # closed throttle (clutch state irrelevant)
  shift_margin_s: 0.3                 # around gear changes
  engaged_rpm_tolerance: 0.05         # clutch engaged when rpm is within 5 % of N_g x rear wheel speed
  residual_lowpass_hz: 1.0            # balance residual bandwidth (~2 independent values per s: the GLR's n_eff)
  min_piece_s: 0.5                    # shortest run of valid samples
  min_lap_fraction: 0.8               # an unclosed last lap of at least this share of the lap time is a lap
  min_glr: 9.0                        # training likelihood-ratio gate (~3 sigma for one parameter)
  max_residual_rms_mps2: 1.0          # ... and leave at most this rms (simulated: clean 0.12-0.15, effects 0.26-0.41;
                                      # prescribed-kinematics sensor-chain logs 1.7: their drive channels are not a bike's)
  mass_min_accel_mps2: 1.0            # mass_offset needs drive: >= mass_min_drive_s of training samples above
  mass_min_drive_s: 2.0               # this acceleration (on a coast-down a mass looks like a drag error)
  min_fit_percent: 65.0               # the nominal balance must explain the log this well (synthetic: CdA x 2 71 %,
                                      # x 1.3 89 %; drive channels not from the bike file 54 %; simulated laps 94-99 %)
                                      # (100 (1 - |r| / |sum of force sizes / m|), valid training samples) or no balance
  # practical sizes: above the nominal balance's own bias on clean simulated laps (seed 5: CdA scale 0.91,
  # -4.5 kg; seeds 201-219: |CdA - 1| <= 0.05, |mass| <= 2 kg, along-track wind -0.7..-1.0 m/s)
  practical_cda_scale: 0.15
  practical_headwind_mps: 2.0
  practical_mass_kg: 5.0
  practical_grade_scale: 0.25         # of the track file's elevation profile heights
  max_cross_track_m: 25.0             # GPS fixes within this of a track file's centreline: the log's track
  # road speed (longitudinal.road_speed): front wheel on its leaned profile radius, GPS Doppler below gps_fuse_hz
  # (clean simulated laps: dv/dt error on the balance samples 0.15 -> 0.10 m/s^2 rms, mean -0.08 -> 0.00)
  lean_radius: 1.0
  gps_fuse_hz: 1.0                    # = the residual bandwidth: the GPS carries the balance's band
  gps_lowpass_hz: 2.0                 # 10 Hz fixes, 0.08 m/s Doppler noise (configs/sensors.yaml)
  roll_lowpass_hz: 1.5
