# Measured-log channels: the 800 Hz logger export (thesis 6.8) that every tool reads and writes.
#
# This file is the machine-readable half of the CSV contract (README "Measured-log CSV format").
# Order matters: it is the CSV column order after t_s, the order of Sample.values (observer/api.py)
# and the order the DBC frames are listed in. Units are SI except where the thesis' logger unit is
# the natural one and the unit is in the name (rpm, pct, mm, bar, deg).
#
#   name      CSV column (exact, contract)
#   unit      physical unit of the column
#   sensor    what measures it on the bike (thesis ch. 6 section)
#   rate_hz   rate at which the channel carries new information; all columns are exported at 800 Hz,
#             slower channels hold their last value between updates (hold: true)
#   min/max   physically plausible range; the daemon counts and flags decoded values outside it.
#             The DBC range (can_dbc/logger_2d.dbc) is the representable range and is wider or equal.
#
# IMU axes (6.6.4, ISO 8855 as ARCHITECTURE.md): x forward, y left, z up, at the IMU mount on the main
# frame (headlight bracket); gyros about the same axes, right-hand rule.
time_column: t_s
sample_rate_hz: 800          # base rate of the 2D logger and the model (thesis 4.9, 6.5.1)
max_gap_periods: 2           # the reader rejects a time step larger than this many sample periods

channels:
  - {name: rpm,               unit: rpm,    sensor: "crank inductive sensor, 12 teeth (6.6.1)",        rate_hz: 800, min: 0.0,    max: 16000.0, hold: false}
  - {name: throttle_pct,      unit: "%",    sensor: "throttle-body potentiometer (6.6.2)",             rate_hz: 800, min: 0.0,    max: 100.0,   hold: false}
  - {name: gear,              unit: "-",    sensor: "calculated, 2D gear speed assistant (6.6.3); 0 = neutral", rate_hz: 100, min: 0.0, max: 6.0, hold: true}
  - {name: ax_mps2,           unit: m/s^2,  sensor: "IMU accelerometer x (6.6.4)",                     rate_hz: 800, min: -78.5,  max: 78.5,    hold: false}
  - {name: ay_mps2,           unit: m/s^2,  sensor: "IMU accelerometer y (6.6.4)",                     rate_hz: 800, min: -78.5,  max: 78.5,    hold: false}
  - {name: az_mps2,           unit: m/s^2,  sensor: "IMU accelerometer z (6.6.4)",                     rate_hz: 800, min: -78.5,  max: 78.5,    hold: false}
  - {name: wx_radps,          unit: rad/s,  sensor: "IMU rate gyro about x (6.6.4)",                   rate_hz: 800, min: -6.5,   max: 6.5,     hold: false}
  - {name: wy_radps,          unit: rad/s,  sensor: "IMU rate gyro about y (6.6.4)",                   rate_hz: 800, min: -6.5,   max: 6.5,     hold: false}
  - {name: wz_radps,          unit: rad/s,  sensor: "IMU rate gyro about z (6.6.4)",                   rate_hz: 800, min: -6.5,   max: 6.5,     hold: false}
  - {name: wheel_front_radps, unit: rad/s,  sensor: "Hall sensor on 6 front disc bolts (6.6.5)",       rate_hz: 800, min: 0.0,    max: 320.0,   hold: false}
  - {name: wheel_rear_radps,  unit: rad/s,  sensor: "Hall sensor on 4 rear disc bolts (6.6.6)",        rate_hz: 800, min: 0.0,    max: 320.0,   hold: false}
  - {name: fork_mm,           unit: mm,     sensor: "150 mm linear potentiometer, zero at top-out (6.6.7)", rate_hz: 800, min: 0.0, max: 150.0, hold: false}
  - {name: rear_stroke_mm,    unit: mm,     sensor: "75 mm linear potentiometer, zero at full extension (6.6.8)", rate_hz: 800, min: 0.0, max: 75.0, hold: false}
  - {name: steer_stroke_mm,   unit: mm,     sensor: "75 mm potentiometer on steering damper, zero straight ahead (6.6.9)", rate_hz: 800, min: -37.5, max: 37.5, hold: false}
  - {name: brake_front_bar,   unit: bar,    sensor: "0-100 bar pressure sensor (6.6.10)",              rate_hz: 800, min: 0.0,    max: 100.0,   hold: false}
  - {name: brake_rear_bar,    unit: bar,    sensor: "0-100 bar pressure sensor (6.6.10)",              rate_hz: 800, min: 0.0,    max: 100.0,   hold: false}
  - {name: shaft_rpm,         unit: rpm,    sensor: "speedometer Hall sensor, 6th gear wheel on gearbox output shaft (6.1)", rate_hz: 800, min: 0.0, max: 8000.0, hold: false}
  - {name: gps_lat_deg,       unit: deg,    sensor: "logger on-board GPS, antenna on tail unit (6.6.12)", rate_hz: 10, min: -90.0,  max: 90.0,    hold: true}
  - {name: gps_lon_deg,       unit: deg,    sensor: "logger on-board GPS (6.6.12)",                    rate_hz: 10,  min: -180.0, max: 180.0,   hold: true}
  - {name: gps_speed_mps,     unit: m/s,    sensor: "logger on-board GPS, lagged (6.6.12)",            rate_hz: 10,  min: 0.0,    max: 100.0,   hold: true}
