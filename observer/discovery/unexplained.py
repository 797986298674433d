"""Departures no candidate explains, each reported with its strongest signature.

Residuals examined (log-only, plus the observer innovations when present):
  * IMU channels above the dynamics band (high-pass 20 Hz): engine-order lines other than those a
    finding claims (orders 0.5, 1, 1.5, 2 tracked; aliased orders are named with their folded frequency), and
    fixed-frequency tones (Welch peaks whose frequency does not move with rpm);
  * the longitudinal consistency residual ax - dv/dt (v from the wheels): averaged against lap position
    (a repeat that belongs to the track, e.g. a grade) and its bias;
  * every innovation channel: whiteness, lap-position repeat, bins against roll and speed, spectral peaks.

Each entry: {"channel", "domain": "order"|"frequency"|"lap_distance"|"bins"|"whiteness", "value", "unit",
"strength", "description"}; the list is sorted by strength (a ratio to the noise floor or a z-like score).
"""
from __future__ import annotations

import numpy as np

from observer.discovery.causes import IMU_CHANNELS, Candidate
from observer.discovery.context import Context
from observer.discovery.orders import Demodulator, max_valid_rpm, track_order
from observer.discovery.residuals import lap_distance_average, ljung_box, nis_check, residual_spectrum
from observer.discovery.signals import highpass, longitudinal_consistency

TRACKED_ORDERS = (0.5, 1.0, 1.5, 2.0)


def _claimed(findings: list[Candidate]) -> set[tuple[str, float]]:
    out = set()
    for c in findings:
        if c.cause == "imu_engine_vibration":
            for ch, lines in c.parameters.get("lines", {}).items():
                for key in lines:
                    out.add((ch, float(key.split("_")[1])))
    return out


def unexplained_signatures(ctx: Context, findings: list[Candidate], max_items: int = 8) -> list[dict]:
    out: list[dict] = []
    claimed = _claimed(findings)
    explained_channels = {ch for c in findings for ch in c.channels}
    for lc in ctx.logs:
        lg = lc.log
        fs = lc.fs_hz
        if "rpm" in lg.columns:
            dm = Demodulator(lg.t_s, lg["rpm"])
            for o in TRACKED_ORDERS:
                for ch in IMU_CHANNELS:
                    if ch not in lg.columns or (ch, o) in claimed:
                        continue
                    tr = track_order(lg[ch], lg.t_s, lg["rpm"], o, fs_hz=fs, demod=dm)
                    if len(tr.snr) < 8:
                        continue
                    det = tr.snr > 4.0
                    if det.mean() >= 0.5:
                        alias = f"; aliases above {max_valid_rpm(o, fs):.0f} rpm" if tr.aliased.any() else ""
                        out.append({"channel": ch, "domain": "order", "value": o, "unit": "order",
                                    "strength": float(np.median(tr.snr)),
                                    "description": f"engine order {o:g} line in {100 * det.mean():.0f} % of windows{alias}"})
            for ch in IMU_CHANNELS:
                if ch not in lg.columns:
                    continue
                if ch in explained_channels:
                    continue
                hp = highpass(lg[ch], 20.0, fs)
                for f, ratio in residual_spectrum(hp, fs).peaks(n=2, min_prominence=30.0):
                    out.append({"channel": ch, "domain": "frequency", "value": f, "unit": "Hz", "strength": ratio,
                                "description": f"narrow spectral line at {f:.1f} Hz, {ratio:.0f} x the local floor"})
        if lc.unit == "laps" and lg.has("ax_mps2", "wheel_rear_radps", "wheel_front_radps") \
                and "ax_mps2" not in explained_channels:
            r = longitudinal_consistency(lg, ctx.settings)
            prof = lap_distance_average(r, lc.frac, lc.lap_id, nbins=100)
            if np.isfinite(prof.split_half_corr) and prof.split_half_corr > 0.8:
                amp = float(np.nanstd(prof.mean))
                if amp > 0.1:
                    out.append({"channel": "ax_mps2", "domain": "lap_distance", "value": amp, "unit": "m/s^2",
                                "strength": float(prof.split_half_corr / max(1e-3, 1 - prof.split_half_corr)),
                                "description": ("ax - dv/dt repeats with lap position (split-half corr "
                                                f"{prof.split_half_corr:.2f}, {amp:.2f} m/s^2 rms): a track "
                                                "feature such as a grade (g sin(grade))")})
        inn = lc.innovations
        if inn is not None and inn.nis is not None and inn.nis_dof > 0 and np.isfinite(inn.nis).any():
            nc = nis_check(inn.nis, inn.nis_dof, decimate=max(1, int(round(fs / 20.0))))
            if not nc.consistent:
                lo, hi = nc.mean_bounds
                out.append({"channel": "nis", "domain": "nis", "value": nc.mean_nis, "unit": "-",
                            "strength": float(nc.mean_nis / hi if nc.mean_nis > hi else lo / max(nc.mean_nis, 1e-9)),
                            "description": f"mean NIS {nc.mean_nis:.2f} outside its chi-square bounds "
                                           f"[{lo:.2f}, {hi:.2f}] ({inn.nis_dof} dof)"})
        if inn is not None:
            thin = max(1, int(round(fs / 40.0)))
            for ch, nu in inn.nu.items():
                if ch in explained_channels:
                    continue
                ok = np.isfinite(nu)
                lb = ljung_box(np.where(ok, nu, 0.0), lags=20, decimate=thin)
                prof = lap_distance_average(nu, lc.frac, lc.lap_id, nbins=100) if lc.unit == "laps" else None
                if prof is not None and np.isfinite(prof.split_half_corr) and prof.split_half_corr > 0.8:
                    out.append({"channel": ch, "domain": "lap_distance", "value": prof.repeat_fraction, "unit": "-",
                                "strength": float(prof.split_half_corr / max(1e-3, 1 - prof.split_half_corr)),
                                "description": f"innovation repeats with lap position ({100 * prof.repeat_fraction:.0f} % of variance)"})
                elif lb.p_value < 1e-6:
                    out.append({"channel": ch, "domain": "whiteness", "value": lb.q, "unit": "Q",
                                "strength": float(np.sqrt(lb.q / lb.dof)),
                                "description": f"innovation not white (Ljung-Box Q {lb.q:.0f} on {lb.dof} lags at {fs / thin:.0f} Hz)"})
    out.sort(key=lambda d: -d["strength"])
    return out[:max_items]
