"""A few seconds of physically consistent straight-line riding, as a measured-log CSV.

Used by run-integration as its payload when ``motobs simulate`` is not available. It is not a
plant simulation: it is a kinematically consistent log (every channel derived from one speed
profile and the drivetrain of thesis Table 6.1) so that the integration run feeds the daemon
plausible, in-range values on every channel, including the slow ones (gear, 10 Hz GPS).

Profile: the rider holds 4th gear and accelerates gently from ``v0`` with a slow throttle
oscillation; the IMU sees the forward acceleration, gravity on z (an accelerometer at rest reads
+g on an up axis) and small pitch/heave motion from the fork; the GPS updates at 10 Hz with a
100 ms lag (6.6.12) and holds between fixes.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

G_MPS2 = 9.80665
# Table 6.1 (teeth): 4th gear 22/31 -> ratio 31/22; primary 36/76 -> 76/36; final 14/42 -> 42/14.
RATIO_4TH = 31.0 / 22.0
RATIO_PRIMARY = 76.0 / 36.0
RATIO_FINAL = 42.0 / 14.0
# Rolling radii, estimates from the tyre sizes (120/70ZR17 front, 180/55ZR17 rear, 17" rim
# radius 0.2159 m + section height), less about 3 % for load: fixture values, not model data.
R_FRONT_M = 0.290
R_REAR_M = 0.305
# Static sags, estimates for a rider on board: fork 35 mm of 150 (6.6.7), rear 25 mm of 75.
FORK_SAG_MM = 35.0
REAR_SAG_MM = 25.0
M_PER_DEG_LAT = 111_320.0


def straight_log(path: str | Path, *, duration_s: float = 3.0, rate_hz: float = 800.0,
                 v0_mps: float = 30.0, accel_mps2: float = 1.5, lat0_deg: float = 52.0715,
                 lon0_deg: float = -1.0162, seed: int = 7) -> int:
    """Write the log to ``path`` with observer.io.csvlog.write_log; return the number of rows."""
    from observer.io.csvlog import write_log

    rng = np.random.default_rng(seed)
    n = int(round(duration_s * rate_hz))
    t = np.arange(n) / rate_hz
    # Speed: constant acceleration plus a 0.5 Hz throttle wobble of +-0.3 m/s^2.
    wob = 0.3 / (2 * np.pi * 0.5)
    v = v0_mps + accel_mps2 * t + wob * (1 - np.cos(2 * np.pi * 0.5 * t))
    a = accel_mps2 + 0.3 * np.sin(2 * np.pi * 0.5 * t)
    x = v0_mps * t + 0.5 * accel_mps2 * t**2 + wob * (t - np.sin(2 * np.pi * 0.5 * t) / (2 * np.pi * 0.5))

    wheel_rear = v / R_REAR_M
    shaft_rpm = wheel_rear * RATIO_FINAL * 60 / (2 * np.pi)
    rpm = shaft_rpm * RATIO_4TH * RATIO_PRIMARY
    # Fork and shock: static sag, squat under acceleration (load transfer), a 2 Hz heave.
    fork = FORK_SAG_MM - 2.0 * a + 1.5 * np.sin(2 * np.pi * 2.0 * t)
    rear = REAR_SAG_MM + 1.5 * a + 1.0 * np.sin(2 * np.pi * 2.0 * t + 0.6)
    pitch_rate = np.gradient(np.deg2rad(0.05) * np.sin(2 * np.pi * 2.0 * t), t)

    def noise(sigma: float) -> np.ndarray:
        return rng.normal(0.0, sigma, n)

    # GPS: 10 Hz fixes, each the position and speed 100 ms before the fix time, held in between.
    fix_idx = (np.floor(t * 10.0) / 10.0 * rate_hz).astype(int)
    lag = int(round(0.1 * rate_hz))
    src = np.clip(fix_idx - lag, 0, n - 1)
    gps_lat = lat0_deg + x[src] / M_PER_DEG_LAT      # riding due north
    cols = {
        "t_s": t,
        "rpm": rpm,
        "throttle_pct": 45.0 + 5.0 * np.sin(2 * np.pi * 0.5 * t),
        "gear": np.full(n, 4.0),
        "ax_mps2": a + noise(0.05),
        "ay_mps2": noise(0.05),
        "az_mps2": G_MPS2 + noise(0.05),
        "wx_radps": noise(0.002),
        "wy_radps": pitch_rate + noise(0.002),
        "wz_radps": noise(0.002),
        "wheel_front_radps": v / R_FRONT_M,
        "wheel_rear_radps": wheel_rear,
        "fork_mm": fork,
        "rear_stroke_mm": rear,
        "steer_stroke_mm": 0.2 * np.sin(2 * np.pi * 1.0 * t),
        "brake_front_bar": np.zeros(n),
        "brake_rear_bar": np.zeros(n),
        "shaft_rpm": shaft_rpm,
        "gps_lat_deg": gps_lat,
        "gps_lon_deg": np.full(n, lon0_deg),
        "gps_speed_mps": v[src],
    }
    write_log(path, cols)
    return n
