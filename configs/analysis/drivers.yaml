# Test-function drivers of the model analyses (observer/analysis, issue 5 items 4c-4g; thesis 4.12, 7.4).
# The rider of configs/rider.yaml (firmware_sim) uses the same controller classes (firmware_sim.control);
# these are the analysis gains, with the thesis's set-point shaping.
roll:
  roll_rate_limit_radps: 1.2     # [T] 7.4.2 set-point rate limit
  roll_filter_tau_s: 0.15        # [T] 7.4.2 first-order low pass after the limiter
  roll_kp_nm_per_rad: 1200.0     # [E] PID on roll error -> steering torque. configs/rider.yaml's untuned
  roll_ki_nm_per_rad_s: 1200.0   #     60 / 5 / 12 lets the 0 -> 50 deg step at 20 m/s lag 20 deg behind the
  roll_kd_nm_per_radps: 100.0    #     set-point and fall over; these follow the shaped set-point (thesis Fig.
                                 #     7.11: counter-steer at 0.2 s, steer reversal at 0.56 s) with a 4 deg
                                 #     overshoot. Kd 180 closes a growing ~10 Hz steer/roll oscillation through
                                 #     the roll-rate term at 50 deg (the bike alone is stable there: wobble zeta
                                 #     0.03, motobs analyze rootlocus); 100 leaves < 0.2 N m of ripple
  steer_torque_limit_nm: 120.0   # [E] a strong rider's push on the bars (0.35 m half-bar, ~340 N)
  update_rate_hz: 800.0          # [T] 4.9: the model's rate (the thesis's test functions run in the model)
speed:
  speed_kp_nm_per_mps: 250.0     # [T] 7.4: "the gains are low" (values [E], as configs/rider.yaml)
  speed_ki_nm_per_m: 40.0
stiff_roll:                      # overrides of 'roll' for observer/analysis/tyre_moments.py only, used where the
                                 # drivers above lose the bike: with the thesis's tyre moments (Fy at the trail
  roll_kp_nm_per_rad: 2400.0     # point, 5.2.10) the 0 -> 50 deg step at 20 m/s needs ~-95 N m settled; with
  roll_ki_nm_per_rad_s: 2400.0   # 1200/1200/100 and 120 N m the torque saturates in the overshoot (60 deg) and
  steer_torque_limit_nm: 400.0   # the front tyre lets go at 1.8 s [E]; these follow the set-point (54 deg max)
