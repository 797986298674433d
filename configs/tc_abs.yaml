# Crash-avoidance strategies (thesis 4.13): traction control and ABS.
# Read by observer.control.crash_avoidance.CrashAvoidance.from_config.
# Slip ratios are relative to the axle's speed along the wheel heading (observer/control/slip.py).

slip:
  # Below this axle speed the slip ratio is not used (TC/ABS do not act). Estimate: at 3 m/s the
  # rear wheel (4 pulses/rev, 2.013 m circumference, ch. 6.6.5) gives ~6 pulses/s, i.e. one pulse
  # per 130 samples at 800 Hz: wheel speed, hence slip, is not resolvable below this.
  min_speed_mps: 3.0

traction_control:
  # Torque reduction at the rear wheel = ktc_nm * max(0, kappa_rear - target(|roll|)) (Fig. 4.38).
  # The thesis gives no value ("a constant, which may be found empirically"). Estimate: first-gear
  # rear-wheel torque of the CBR600RR is ~60 N m (crank) * 76/36 * 32/12 * 42/14 (Table 6.1) ~ 1000
  # N m; a slip error of 0.1 should remove all of it -> 1.0e4 N m per unit slip.
  ktc_nm: 10000.0
  # Slip target against |roll| (the slip below which TC does not intervene). The thesis shows the
  # table only as a block (Fig. 4.38), no numbers. Estimate: upright, a little below the usual
  # pure-slip Fx peak of a sport rear tyre (kappa ~0.12-0.15, Fig. 5.2 shape); lowered with roll
  # because lateral force uses up the friction ellipse (combined slip, Gxa) and the tread narrows
  # (Fig. 4.14) -- the lower the target, the earlier TC acts at full lean.
  roll_deg:    [0.0,  10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
  slip_target: [0.12, 0.115, 0.10, 0.085, 0.07, 0.055, 0.045]

abs:
  # Factor = clip(1 + kabs * (kappa - target), min_factor, 1) for kappa < target (4.13.2).
  # kabs 2.0 is the thesis's worked example (slip -0.1, target -0.05 -> 0.9).
  kabs: 2.0
  # The factor never goes below this (a fully released brake is allowed: pure strategy of 4.13.2).
  min_factor: 0.0
  front:
    # Normal target -0.05: the thesis's worked example. The thesis set "conservative limits for
    # illustration"; -0.05 is well inside the linear Fx(kappa) region of Fig. 5.2.
    slip_target: -0.05
    # Stricter target after activation, kept until slip recovers past it (hysteresis). Estimate:
    # 60 % of the normal target, enough to pull slip back into the linear region (4.13.2).
    strict_slip_target: -0.03
    # Wheelie: ABS disabled when the fork is within margin_m of full extension (4.13.2).
    # q1 is the extension from fully compressed (observer/model/layout.py). full_extension_m must
    # equal the bike's fork travel: 120 mm is the 2004 CBR600RR's published front wheel travel
    # (Honda spec); configs/bikes/cbr600rr.yaml is the authority -- keep the two equal.
    # Margin 5 mm: well above the fork sensor's resolution (150 mm / 65535), well below the
    # loaded sag (Table 4.7 mean q1 0.076 m means ~45 mm sag when running).
    wheel_lift_disable:
      full_extension_m: 0.120
      margin_m: 0.005
  rear:
    # The rear ABS works in the same way (4.13.2); same targets as the front (thesis gives none).
    # No wheel-lift gate at the rear: the thesis describes none.
    slip_target: -0.05
    strict_slip_target: -0.03
