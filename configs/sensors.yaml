# Sensor and logger models of the 2D Datarecording system on the CBR600RR (thesis ch. 6), used by
# firmware_sim/sensors/ to turn the truth plant's signals into the 800 Hz measured log
# (configs/channels.yaml). Provenance on every value: thesis section, or "estimate" with the reason.
#
# Points are in the bike's reference pose (configs/bikes/README.md): ISO axes x forward, y left, z up,
# m, rear tyre contact point at the origin, main-frame axes parallel to the ground.
#
# Geometry shared with the plant is read from configs/bikes/cbr600rr.yaml when that file has it
# (firmware_sim.sensors.suite.bike_geometry): imu.mount_a_m <- geometry.imu, fork.q1_topout_m <-
# front_suspension.spring.travel_m, rear.q2_topout_rad <- rear_suspension.q2_full_extension_rad,
# rear.a/b/c_mm <- rear_suspension.stroke_sensor. The values here are the fallbacks.

logger:
  base_rate_hz: 800            # 2D logger base sampling rate; CSV export rate (6.5.1, 6.8)
  truth_rate_hz: 1600          # the plant's output rate the sensors consume (IMU internal rate, 6.6.4)

adc:                           # sensor interface unit / logger analogue inputs (6.5.1)
  bits: 16
  noise_digits_rms: 0.6        # estimate: ~0.5-1 LSB of a 16-bit ADC on a 5 V reference

imu:                           # 2D IMU on the headlight bracket (6.6.4)
  internal_rate_hz: 1600       # sampled internally at 1600 Hz, moving average to the output rate (6.6.4)
  mount_a_m: [1.25, 0.0, 0.86] # fallback = the bike file's geometry.imu (headlight/instrument bracket)
  misalignment_deg: [0.0, 0.0, 0.0]   # roll, pitch, yaw of the IMU axes relative to frame A; 0 because
                                      # the bracket angle was set with a clinometer so the IMU is level
                                      # in the reference attitude (6.6.4, Fig. 6.9)
  accel_range_mps2: 49.03      # estimate: +-5 g MEMS accelerometer range
  gyro_range_radps: 5.236      # estimate: +-300 deg/s MEMS rate gyro range
  accel_noise_density_mps2_per_rthz: 0.0025   # estimate: ~250 ug/sqrt(Hz), automotive MEMS
  gyro_noise_density_radps_per_rthz: 0.00026  # estimate: ~0.015 deg/s/sqrt(Hz)
  accel_resolution_mps2: 0.0015               # estimate: 16-bit over +-5 g
  gyro_resolution_radps: 0.00016              # estimate: 16-bit over +-300 deg/s

wheel_front:                   # Hall sensor on the six front disc bolts (6.6.5)
  pulses_per_rev: 6
  debounce_s: 0.0005           # the channel's spurious-pulse timeout (6.5.2); estimate, well below the
                               # shortest real period (6 pulses at 320 rad/s: 3.3 ms)
  zero_timeout_s: 0.5          # estimate: speed reads 0 when no edge for this long (0.6 m/s front)
  timer_resolution_s: 1.0e-6   # estimate: edge time-stamp resolution of the interface
  tooth_angle_error_deg_rms: 0.05   # estimate: bolt-circle spacing error (fixed pattern per seed)
wheel_rear:                    # Hall sensor on the four rear disc bolts (6.6.6)
  pulses_per_rev: 4
  debounce_s: 0.0005           # as wheel_front (estimate; 4 pulses at 300 rad/s: 5.2 ms period)
  zero_timeout_s: 0.5          # as wheel_front (estimate: 1.0 m/s rear)
  timer_resolution_s: 1.0e-6   # as wheel_front (estimate)
  tooth_angle_error_deg_rms: 0.05   # as wheel_front (estimate)
engine_speed:                  # inductive sensor on the 12-tooth crank trigger wheel (6.6.1)
  pulses_per_rev: 12
  debounce_s: 0.0001           # estimate, below the shortest period (12 teeth at 15,500 rpm: 0.32 ms)
  zero_timeout_s: 0.2          # estimate: rpm reads 0 below ~25 rpm (engine stopped)
  timer_resolution_s: 1.0e-6   # estimate, as the wheel channels
  tooth_angle_error_deg_rms: 0.0    # machined trigger wheel, "oriented accurately" (6.6.1)
output_shaft:                  # speedometer Hall sensor reading the 6th gear wheel (6.1)
  pulses_per_rev: 28           # the driven 6th gear on the output shaft has 28 teeth (Table 6.1);
                               # assumption: the thesis says the sensor reads "the 6th gear wheel"
  debounce_s: 0.0001           # estimate, below the shortest period (28 teeth, 6th at 15,500 rpm: 0.34 ms)
  zero_timeout_s: 0.5          # estimate, as the wheel channels
  timer_resolution_s: 1.0e-6   # estimate, as the wheel channels
  tooth_angle_error_deg_rms: 0.0    # machined gear teeth

throttle:                      # rotary potentiometer on the throttle body, logger analogue input (6.6.2)
  digits_closed: 6200          # estimate: pot output at closed throttle (~0.47 V of 5 V)
  digits_open: 58900           # estimate: pot output at full throttle (~4.49 V)
                               # calibration: full-range sweep sets 0 % and 100 % automatically (6.6.2)

fork:                          # 150 mm linear potentiometer on the left fork leg (6.6.7)
  full_scale_mm: 150.0         # multiplier 150/(2^16 - 1) mm per digit (6.6.7)
  raw_at_zero_mm: 4.0          # estimate: pot position at top-out (the channel is zeroed there, 6.6.7)
  q1_topout_m: 0.120           # fork extension q1 at top-out = the fork travel (q1 is measured from
                               # fully compressed): CBR600RR 120 mm (Honda); fallback of the bike file
rear:                          # 75 mm linear potentiometer between frame and swing-arm (6.6.8)
  full_scale_mm: 75.0          # multiplier 75/(2^16 - 1) (6.6.8)
  raw_at_zero_mm: 3.0          # estimate
  a_mm: 241.0                  # sensor length at full extension (6.6.8)
  b_mm: 485.0                  # pivot to swing-arm mount (6.6.8; side assignment: see strokes.py)
  c_mm: 370.0                  # pivot to frame mount (6.6.8)
  q2_topout_rad: 0.18696       # swing-arm angle q2 at full extension (fallback = the bike file's value:
                               # 130 mm wheel travel about the lap-mean q2 0.137 rad of Table 4.7)
steering:                      # 75 mm potentiometer on the steering damper (6.6.9)
  full_scale_mm: 75.0
  raw_at_zero_mm: 37.5         # estimate: mounted at mid-travel with the steering straight ahead
  arm_radius_mm: 65.0          # derived geometry (figure 6.24 only): damper rod end on the triple clamp
                               # at this radius from the steering axis, damper transverse (perpendicular
                               # to the arm) straight ahead; 29 mm stroke at 27 deg lock (estimate)
  damper_length_mm: 260.0      # estimate: rod end to frame mount, straight ahead

brake_front:                   # 0-100 bar pressure sensor (6.6.10)
  full_scale_bar: 100.0        # multiplier 100/(2^16 - 1), offset 0 (6.6.10)
brake_rear:
  full_scale_bar: 100.0        # as the front sensor (6.6.10)

gps:                           # logger on-board GPS, antenna on the tail unit (6.6.12, Fig. 6.26)
  rate_hz: 10.0                # channels.yaml
  latency_s: 0.10              # estimate: receiver solution + transfer delay ("lagged", 6.6.12)
  antenna_a_m: [-0.35, 0.0, 0.95]   # estimate: tail unit, behind the rear axle line, ~0.95 m high
  position_noise_m: 0.4        # estimate: white part of the horizontal error, 1 sigma per axis
  position_walk_m: 0.8         # estimate: slowly varying part (first-order Markov, 1 sigma per axis)
  position_walk_tau_s: 30.0    # estimate: correlation time of the slowly varying part
  speed_noise_mps: 0.08        # estimate: Doppler speed noise, 1 sigma
gear_assistant:                # 2D "gear speed assistant": calculated gear channel (6.6.3)
  speed_source: gps            # vehicle speed from GPS speed (6.6.3)
  rear_rolling_radius_m: 0.316 # the assistant's speed-to-wheel conversion: the effective rolling radius
                               # from the thesis's Ks_r = -10.02 = -1/R^2 (4.5.5), as the bike file
  tolerance: 0.06              # a gear is recognised within +-6 % of its rpm/speed ratio (estimate)
  min_speed_mps: 3.0           # estimate: below this the rpm/speed ratio is too noisy to name a gear
