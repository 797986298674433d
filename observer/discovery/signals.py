"""Derived signals and riding segments from the measured log alone (no model).

* Road speed from each wheel, v_w = omega_w R_w,nominal, and the GPS speed.
* GPS course rate: heading of successive GPS fixes (10 Hz), unwrapped, differentiated and smoothed
  over ~1 s, then held onto the 800 Hz base. Independent of the IMU, so it can select straights for
  checking the gyros without the gyros choosing their own test samples.
* Straights: |course rate| below a threshold and speed above a minimum, for at least a minimum time;
  without GPS, |wz| is used instead (and the evidence says so).
* Steady riding: straight, |ax| small, brakes off (no drive or brake slip on either tyre).
* Coasting: throttle closed, brakes off, freewheel (neutral or clutch pulled: rpm does not match the
  gearbox output shaft in any gear), upright.

The time base is the log's; masks are boolean arrays of its length.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import butter, sosfiltfilt

from observer.discovery.laps import gps_fix_indices, latlon_to_local_m
from observer.discovery.logdata import LogData
from observer.discovery.settings import Settings


def lowpass(x: np.ndarray, fc_hz: float, fs_hz: float, order: int = 2) -> np.ndarray:
    """Zero-phase Butterworth low-pass (no delay: used on both sides of every comparison)."""
    sos = butter(order, fc_hz / (fs_hz / 2), output="sos")
    return sosfiltfilt(sos, np.asarray(x, float))


def highpass(x: np.ndarray, fc_hz: float, fs_hz: float, order: int = 4) -> np.ndarray:
    sos = butter(order, fc_hz / (fs_hz / 2), btype="high", output="sos")
    return sosfiltfilt(sos, np.asarray(x, float))


def min_duration(mask: np.ndarray, n_min: int) -> np.ndarray:
    """Keep only runs of True at least n_min samples long."""
    m = np.asarray(mask, bool)
    out = np.zeros_like(m)
    d = np.diff(np.r_[0, m.astype(int), 0])
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    for a, b in zip(starts, ends):
        if b - a >= n_min:
            out[a:b] = True
    return out


def wheel_speed_mps(log: LogData, settings: Settings, wheel: str) -> np.ndarray:
    return log[f"wheel_{wheel}_radps"] * settings.nominal.radius(wheel)


def gps_course_rate(log: LogData, baseline_s: float = 2.0) -> np.ndarray | None:
    """Course rate, rad/s, from the GPS track; None without usable GPS.

    A fix-to-fix heading is far too noisy (0.4 m noise over a 4 m step at 40 m/s is 0.1 rad), so the
    course at fix k is the direction of the chord from fix k-h to fix k+h (h fixes ~ baseline_s / 2
    each side) and the rate is the change of that course between fixes k-h and k+h over their time.
    """
    if not log.has("gps_lat_deg", "gps_lon_deg"):
        return None
    idx = gps_fix_indices(log["gps_lat_deg"], log["gps_lon_deg"])
    if len(idx) < 20:
        return None
    lat, lon = log["gps_lat_deg"][idx], log["gps_lon_deg"][idx]
    e, n = latlon_to_local_m(lat, lon, lat[0], lon[0])
    tf = log.t_s[idx]
    h = max(1, int(round(0.5 * baseline_s / max(np.median(np.diff(tf)), 1e-3))))
    if len(idx) < 4 * h + 2:
        return None
    de, dn = e[2 * h:] - e[:-2 * h], n[2 * h:] - n[:-2 * h]
    chord = np.hypot(de, dn)
    course = np.unwrap(np.arctan2(dn, de))            # course at fix k = h .. N-h-1
    tc = tf[h:-h]
    rate = (course[2 * h:] - course[:-2 * h]) / (tc[2 * h:] - tc[:-2 * h])
    tr = tc[h:-h]
    moving = (chord[h:-h] > 2.0)
    if moving.sum() < 10:
        return None
    rate = np.where(moving, rate, np.nan)
    out = np.interp(log.t_s, tr[moving], rate[moving])
    # not moving: unknown course rate -> +inf so that it never counts as straight
    still = np.interp(log.t_s, tr, (~moving).astype(float)) > 0.5
    out[still] = np.inf
    return out


def straight_mask(log: LogData, settings: Settings) -> tuple[np.ndarray, str]:
    """(mask, how): straights by GPS course rate, or by |wz| when the log has no usable GPS."""
    seg = settings.segments
    rate = gps_course_rate(log)
    v = wheel_speed_mps(log, settings, "rear") if "wheel_rear_radps" in log.columns else log["gps_speed_mps"]
    if rate is not None:
        m, how = np.abs(rate) < seg.straight_yaw_rate_radps, "GPS course rate"
    else:
        m, how = np.abs(lowpass(log["wz_radps"], 1.0, log.fs_hz)) < seg.straight_yaw_rate_radps, "|wz| (no GPS)"
    m &= v > seg.straight_min_speed_mps
    return min_duration(m, int(seg.straight_min_s * log.fs_hz)), how


def steady_mask(log: LogData, settings: Settings, straight: np.ndarray) -> np.ndarray:
    seg = settings.segments
    fs = log.fs_hz
    m = straight & (np.abs(lowpass(log["ax_mps2"], 2.0, fs)) < seg.steady_max_ax_mps2)
    for b in ("brake_front_bar", "brake_rear_bar"):
        if b in log.columns:
            m &= log[b] < seg.brake_off_bar
    return min_duration(m, int(0.5 * fs))


def freewheel_mask(log: LogData, settings: Settings, straight: np.ndarray) -> np.ndarray:
    """Coasting with the drivetrain disconnected (module docstring)."""
    seg = settings.segments
    fs = log.fs_hz
    m = straight.copy()
    if "throttle_pct" in log.columns:
        m &= log["throttle_pct"] < seg.coast_throttle_pct
    for b in ("brake_front_bar", "brake_rear_bar"):
        if b in log.columns:
            m &= log[b] < seg.brake_off_bar
    disconnected = np.zeros(log.n, dtype=bool)
    if "gear" in log.columns:
        disconnected |= log["gear"] < 0.5
    if log.has("rpm", "shaft_rpm"):
        # clutch pulled: engine/shaft ratio jumps around instead of sitting on a gear ratio
        ratio = log["rpm"] / np.maximum(log["shaft_rpm"], 1.0)
        lr = np.log(np.maximum(ratio, 1e-3))
        rough = np.abs(np.gradient(lowpass(lr, 2.0, fs), 1 / fs)) > 0.5
        disconnected |= min_duration(rough, int(0.2 * fs))
    m &= disconnected
    return min_duration(m, int(seg.coast_min_s * fs))


def derivative(x: np.ndarray, fs_hz: float, window_s: float = 0.25) -> np.ndarray:
    """Savitzky-Golay first derivative (quadratic, window_s): differentiates pulse-quantised speeds
    without amplifying their steps."""
    from scipy.signal import savgol_filter
    w = max(5, int(round(window_s * fs_hz)) | 1)
    return savgol_filter(np.asarray(x, float), w, 2, deriv=1, delta=1.0 / fs_hz)


def smooth(x: np.ndarray, fs_hz: float, window_s: float = 0.25) -> np.ndarray:
    """Savitzky-Golay smoothing with the same kernel family as :func:`derivative` (zero phase)."""
    from scipy.signal import savgol_filter
    w = max(5, int(round(window_s * fs_hz)) | 1)
    return savgol_filter(np.asarray(x, float), w, 2)


def pulse_compensated_speed(log: LogData, settings: Settings, wheel: str) -> np.ndarray:
    """Wheel road speed with the pulse-timing lag removed: a pulse-timed channel reports, on average,
    the speed of pulse_lag_periods pulse periods ago (firmware_sim/sensors/pulses.py: period between the
    last two edges, held until the next), so it is read that much later: v(t) ~ v_meas(t + lag(t))."""
    n = settings.nominal
    w = log[f"wheel_{wheel}_radps"]
    lag = n.pulse_lag_periods * 2 * np.pi / (n.pulses(wheel) * np.maximum(w, 1.0))
    lag = np.minimum(lag, 0.25)
    return np.interp(log.t_s + lag, log.t_s, w) * n.radius(wheel)


def longitudinal_consistency(log: LogData, settings: Settings) -> np.ndarray:
    """ax - dv/dt, m/s^2: zero on a flat road for a correct IMU and wheel model; g sin(grade) on a
    grade (the accelerometer reads specific force). Both sides get the same zero-phase filtering."""
    fs = log.fs_hz
    v = 0.5 * (pulse_compensated_speed(log, settings, "front") + pulse_compensated_speed(log, settings, "rear"))
    # integrate ax so that both sides pass through exactly the same filter (low-pass, then the
    # Savitzky-Golay derivative); the integration constant and slow drift do not survive the derivative
    v_ax = np.concatenate([[0.0], np.cumsum(0.5 * (log["ax_mps2"][1:] + log["ax_mps2"][:-1]) * np.diff(log.t_s))])
    return derivative(lowpass(v_ax - v, 2.0, fs), fs, 0.5)
