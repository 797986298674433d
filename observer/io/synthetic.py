"""Synthetic measured logs for tests and benchmarks (NOT the simulator, which is firmware_sim).

A kinematically consistent ride: speed v(t) and yaw rate psi_dot(t) are smooth functions; lean is
the balanced steady-turn roll tan(phi) = -v psi_dot / g; the IMU rates are the world rates seen in
the rolled main frame (w_x = phi_dot, w_y = psi_dot sin phi, w_z = psi_dot cos phi); the balanced
specific force is along body z (a_y ~ 0, a_z = g / cos phi); wheel speeds are v / r with a small
rear slip under drive; engine speed follows the gear ratios of Table 6.1; GPS is held at 10 Hz.
Small Gaussian noise on the fast channels. Every channel stays inside configs/channels.yaml ranges.
"""
from __future__ import annotations

import numpy as np

from observer.io.channels import load_channels

# Table 6.1 gear ratios (teeth): gearbox driven/drive, primary 76/36, final 42/14.
_GEARBOX = np.array([32 / 12, 31 / 16, 29 / 18, 31 / 22, 29 / 23, 28 / 24])
_PRIMARY = 76 / 36
_FINAL = 42 / 14
_G = 9.81


def synthetic_log(duration_s: float = 5.0, *, seed: int = 0, t0: float = 0.0, r_front_m: float = 0.291,
                  r_rear_m: float = 0.305, noise: bool = True) -> dict[str, np.ndarray]:
    """Columns of a plausible 800 Hz log (channels.yaml order, t_s first)."""
    ch = load_channels()
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * ch.sample_rate_hz))
    t = t0 + np.arange(n) / ch.sample_rate_hz
    tau = t - t0
    v = 22.0 + 8.0 * np.sin(2 * np.pi * tau / 8.0)                      # m/s
    dv = 8.0 * 2 * np.pi / 8.0 * np.cos(2 * np.pi * tau / 8.0)
    psi_dot = -0.45 * np.sin(2 * np.pi * tau / 6.0)                     # rad/s, right turn first
    phi = np.arctan(-v * psi_dot / _G)
    phi_dot = np.gradient(phi, tau) if n > 1 else np.zeros(n)
    psi = np.cumsum(psi_dot) / ch.sample_rate_hz
    x = np.cumsum(v * np.cos(psi)) / ch.sample_rate_hz
    y = np.cumsum(v * np.sin(psi)) / ch.sample_rate_hz
    kappa_r = np.clip(0.004 * dv, 0.0, 0.05)
    w_f = v / r_front_m
    w_r = v * (1 + kappa_r) / r_rear_m
    wheel_rpm = w_r * 60 / (2 * np.pi)
    shaft = wheel_rpm * _FINAL
    # highest gear keeping the engine above 7000 rpm
    eng_all = shaft[:, None] * _GEARBOX[None, :] * _PRIMARY
    ok = eng_all >= 7000.0
    gear_idx = np.where(ok.any(axis=1), 5 - np.argmax(ok[:, ::-1], axis=1), 0)
    rpm = eng_all[np.arange(n), gear_idx]
    gear = (gear_idx + 1).astype(float)
    throttle = np.clip(35.0 + 12.0 * dv, 0.0, 100.0)
    brake_f = np.clip(-3.0 * dv, 0.0, 100.0)
    brake_r = 0.3 * brake_f
    fork = 45.0 + 0.8 * brake_f + 6.0 * (1 / np.cos(phi) - 1) * 20
    rear = 22.0 - 0.5 * brake_f + 0.3 * throttle * 0.2
    steer = np.clip(60.0 * 1.3789 * psi_dot / np.maximum(v, 1.0), -30, 30)  # mm, ~ kinematic steer
    cols = {
        "t_s": t, "rpm": rpm, "throttle_pct": throttle, "gear": gear,
        "ax_mps2": dv, "ay_mps2": np.zeros(n), "az_mps2": _G / np.cos(phi),
        "wx_radps": phi_dot, "wy_radps": psi_dot * np.sin(phi), "wz_radps": psi_dot * np.cos(phi),
        "wheel_front_radps": w_f, "wheel_rear_radps": w_r, "fork_mm": fork, "rear_stroke_mm": rear,
        "steer_stroke_mm": steer, "brake_front_bar": brake_f, "brake_rear_bar": brake_r, "shaft_rpm": shaft,
    }
    if noise:
        sd = {"ax_mps2": 0.3, "ay_mps2": 0.3, "az_mps2": 0.5, "wx_radps": 0.01, "wy_radps": 0.01,
              "wz_radps": 0.01, "fork_mm": 0.2, "rear_stroke_mm": 0.1, "steer_stroke_mm": 0.05, "rpm": 20.0}
        for k, s in sd.items():
            cols[k] = cols[k] + rng.normal(0.0, s, n)
    # GPS at 10 Hz, own phase, held; speed lagged by one fix.
    fix = np.floor((tau + 0.037) / 0.1).astype(int)
    first = np.searchsorted(fix, fix)  # index of the first tick of each fix period
    lat0, lon0, R = 54.62, -6.15, 6_371_000.0                          # Nutts Corner, approx.
    lat = lat0 + np.degrees(y / R)
    lon = lon0 + np.degrees(x / (R * np.cos(np.radians(lat0))))
    cols["gps_lat_deg"] = lat[first]
    cols["gps_lon_deg"] = lon[first]
    lag = np.maximum(first - 80, 0)
    cols["gps_speed_mps"] = v[lag]
    for c in ch.channels:
        cols[c.name] = np.clip(cols[c.name], c.min, c.max)
    return {k: cols[k] for k in ch.columns}
