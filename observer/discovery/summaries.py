"""Per-channel residual summaries for the report: the numbers of residuals.summarise for every residual
discovery has, log-only consistency residuals and (when present) the observer's innovations.

Log-only residuals (zero for a correct sensor description on any road and riding):
    ax_consistency_mps2    ax - dv/dt (signals.longitudinal_consistency; g sin(grade) on a grade)
    wheel_ratio            v_rear / v_front - 1 on steady straights (rolling radii, slip)
    gps_speed_mps          v_gps - v_front(t - latency) at fix arrivals, front brake off
    w{x,y,z}_radps         the gyros on straights (true rates average to zero)
Binning variables: roll proxy atan(v psi_dot / g) (4.6: a_c = v omega), lateral acceleration ay, speed.
Cross-correlation partners: throttle, front brake pressure, rpm.
"""
from __future__ import annotations

import numpy as np

from observer.discovery.context import Context, LogContext
from observer.discovery.residuals import summarise
from observer.discovery.signals import longitudinal_consistency, lowpass, pulse_compensated_speed, steady_mask, wheel_speed_mps


def _binning(lc: LogContext, ctx: Context) -> dict[str, np.ndarray]:
    lg, s = lc.log, ctx.settings
    fs = lc.fs_hz
    out = {}
    if lg.has("wheel_front_radps", "wy_radps", "wz_radps"):
        v = lowpass(wheel_speed_mps(lg, s, "front"), 2.0, fs)
        wy, wz = lowpass(lg["wy_radps"], 2.0, fs), lowpass(lg["wz_radps"], 2.0, fs)
        yaw = np.sign(wz) * np.hypot(wy, wz)
        out["roll_proxy_rad"] = -np.arctan(v * yaw / s.nominal.gravity_mps2)   # ISO: right turn, roll > 0
        out["speed_mps"] = v
    if "ay_mps2" in lg.columns:
        out["ay_mps2"] = lowpass(lg["ay_mps2"], 2.0, fs)
    return out


def _partners(lc: LogContext) -> dict[str, np.ndarray]:
    return {c: lc.log[c] for c in ("throttle_pct", "brake_front_bar", "rpm") if c in lc.log.columns}


def log_residuals(lc: LogContext, ctx: Context) -> dict[str, np.ndarray]:
    """The log-only residual series (NaN where a residual is not defined)."""
    lg, s = lc.log, ctx.settings
    out: dict[str, np.ndarray] = {}
    if lg.has("ax_mps2", "wheel_front_radps", "wheel_rear_radps"):
        out["ax_consistency_mps2"] = longitudinal_consistency(lg, s)
        st = steady_mask(lg, s, lc.straight)
        vf, vr = wheel_speed_mps(lg, s, "front"), wheel_speed_mps(lg, s, "rear")
        with np.errstate(divide="ignore", invalid="ignore"):
            out["wheel_ratio"] = np.where(st & (vf > 5), vr / vf - 1.0, np.nan)
    if lg.has("gps_speed_mps", "wheel_front_radps"):
        g = lg["gps_speed_mps"]
        v = lowpass(pulse_compensated_speed(lg, s, "front"), 5.0, lc.fs_hz)
        e = np.full(lg.n, np.nan)
        k = np.flatnonzero(np.r_[False, np.diff(g) != 0])
        e[k] = g[k] - np.interp(lg.t_s[k] - s.nominal.gps_latency_s, lg.t_s, v)
        out["gps_speed_mps"] = e          # defined at fix arrivals only (10 Hz)
    for c in ("wx_radps", "wy_radps", "wz_radps"):
        if c in lg.columns:
            out[c] = np.where(lc.straight, lg[c], np.nan)
    return out


#: bandwidth each residual is whiteness-tested at (Hz): a low-passed residual is coloured below its own
#: filter by construction, so it is thinned to twice its bandwidth before the Ljung-Box test
BANDWIDTH_HZ = {"ax_consistency_mps2": 1.0, "wheel_ratio": 5.0, "gps_speed_mps": 400.0}   # GPS: already 10 Hz samples


def residual_summaries(ctx: Context) -> list[dict]:
    """One summary dict per (log, residual channel); the observer's innovations are included when present."""
    rows = []
    for lc in ctx.logs:
        series = dict(log_residuals(lc, ctx))
        if lc.innovations is not None:
            series.update({f"innovation:{k}": v for k, v in lc.innovations.nu.items()})
        by = _binning(lc, ctx)
        partners = _partners(lc)
        frac = lc.frac if lc.unit == "laps" else None
        for name, e in series.items():
            ok = np.isfinite(e)
            if ok.sum() < 100:
                continue
            try:
                srow = summarise(name, e, lc.log.t_s, lc.fs_hz, by=by, others=partners, frac=frac,
                                 lap_id=lc.lap_id if frac is not None else None,
                                 whiteness_hz=BANDWIDTH_HZ.get(name, 20.0))
            except ValueError:
                continue
            d = srow.as_dict()
            d["log"] = lc.log.source
            rows.append(d)
    return rows
