"""The library of candidate causes: what could make the data depart from the nominal model.

Each cause is a registered class with
  * ``name`` and ``parameters``: the simulator's effect name and parameter names and units
    (firmware_sim/effects.py CATALOGUE; the table EFFECT_PARAMETERS below is the single mapping,
    checked against the catalogue by the tests when firmware_sim is importable);
  * a signature: a statistic computed on the training laps only, which gates the candidate (a cause
    whose signature is absent is not proposed at all, so a clean log cannot pick up a "gain" from
    fitting noise);
  * a model extension fitted on the training laps: an augmented bias (gyro bias, stroke offset), a
    sensor-model correction (a delay found by cross-correlation, an rpm-tracking notch, a rolling-
    radius scale), or a physical parameter re-estimated by least squares or golden section (CdA,
    headwind; the tyre, mass, brake and lean parameters through the observer, see innovations.py);
  * a gain metric: per-sample errors on the held-out laps before and after the extension, which
    pipeline.py turns into a lap-block bootstrap (significance.py).

``source`` says what a cause needs: "log" (the measured log and simple kinematics: implemented here),
"observer" (the observer's innovations or a re-run of its model: innovations.py, to be fed by the
observer of issue 7), or both.

Sign conventions are the log's (ISO 8855: x forward, y left, z up; ARCHITECTURE.md).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
import numpy as np

from observer.discovery.context import Context, LogContext
from observer.discovery.fitting import golden_section
from observer.discovery.orders import Demodulator, rpm_notch, track_order
from observer.discovery.residuals import estimate_delay_s, estimate_shift_s
from observer.discovery.signals import (derivative, freewheel_mask, gps_course_rate, highpass, lowpass,
                                        min_duration, steady_mask, wheel_speed_mps)

# Simulator effect name -> {parameter: unit}, from firmware_sim/effects.py CATALOGUE (issue 6).
# The one table to update if the simulator renames something.
EFFECT_PARAMETERS: dict[str, dict[str, str]] = {
    "imu_engine_vibration": {"amp_mps2": "m/s^2", "rpm_exponent": "-", "order1_ratio": "-", "y_ratio": "-", "x_ratio": "-",
                             "gyro_radps": "rad/s", "gyro_x_ratio": "-", "rpm_ref": "rpm", "bracket_hz": "Hz",
                             "bracket_zeta": "-", "lf_z_mps2": "m/s^2", "lf_y_mps2": "m/s^2", "lf_tau_s": "s"},
    "gyro_bias": {"axis": "-", "radps": "rad/s"},
    "channel_delay": {"channel": "-", "s": "s"},
    "stroke_sensor_offset": {"channel": "-", "mm": "mm"},
    "wheel_radius_error": {"wheel": "-", "scale": "-"},
    "road_grade": {"profile": "-", "scale": "-"},
    "rider_lean": {"m_per_rad": "m/rad"},
    "tyre_lateral_grip": {"wheel": "-", "scale": "-"},
    "mass_offset": {"kg": "kg", "x_m": "m", "y_m": "m", "z_m": "m"},
    "aero_drag": {"scale": "-"},
    "brake_gain": {"wheel": "-", "scale": "-"},
    "headwind": {"mps": "m/s", "from_deg": "deg"},
}

#: engine speed at which vibration amplitudes are quoted (4.6: 12,670 rpm; the simulator's default rpm_ref)
VIBRATION_RPM_REF = 12670.0


@dataclass
class Candidate:
    """A proposed cause with its fitted extension and its held-out errors (pooled over logs)."""

    cause: str
    parameters: dict
    evidence: str
    channels: list[str]
    score: float                     # training signature strength (z-like; larger = stronger)
    practical: bool                  # fitted size beyond the practical threshold (settings.practical)
    e_before: np.ndarray             # held-out per-sample errors before the extension
    e_after: np.ndarray              # ... and after
    blocks: np.ndarray               # bootstrap block id per error sample
    group: str = ""                  # mutually exclusive alternatives share a group (keep the best)
    unit: str = ""                   # unit of e_before / e_after
    plots: dict = field(default_factory=dict)   # data for report.py
    y_meas: np.ndarray | None = None  # held-out measured values behind e (for fit %), when meaningful


class Cause:
    name: str = ""
    source: str = "log"
    summary: str = ""
    signature: str = ""
    extension: str = ""
    gain_metric: str = ""

    @property
    def parameters(self) -> dict[str, str]:
        return EFFECT_PARAMETERS[self.name]

    def candidates(self, ctx: Context) -> list[Candidate]:
        """Log-only scoring; observer-based causes return [] here and are scored in innovations.py."""
        return []

    def explains(self, mine: Candidate, other: Candidate) -> bool:
        """True when this cause's finding ``mine`` accounts for the departure behind ``other`` (the
        pipeline then reports only ``mine``); e.g. an added mass explains the stroke offsets of its sag."""
        return False

    def describe(self) -> str:
        params = ", ".join(f"{k} [{u}]" for k, u in self.parameters.items())
        return (f"{self.name}  (needs: {self.source})\n    {self.summary}\n    parameters: {params}\n"
                f"    signature: {self.signature}\n    extension: {self.extension}\n    gain: {self.gain_metric}")


REGISTRY: dict[str, Cause] = {}


def register(cls: type[Cause]) -> type[Cause]:
    inst = cls()
    if inst.name not in EFFECT_PARAMETERS:
        raise KeyError(f"cause {inst.name!r} has no entry in EFFECT_PARAMETERS")
    REGISTRY[inst.name] = inst
    return cls


# ----------------------------------------------------------------------------- helpers
def _pool(parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]]):
    if not parts:
        return np.array([]), np.array([]), np.array([], dtype=int)
    b = np.concatenate([p[0] for p in parts])
    a = np.concatenate([p[1] for p in parts])
    k = np.concatenate([p[2] for p in parts])
    ok = np.isfinite(b) & np.isfinite(a) & (k >= 0)
    return b[ok], a[ok], k[ok]


def _finite_like(ys: list[np.ndarray], parts) -> np.ndarray:
    """The reference values pooled exactly as _pool pools the errors (same finite-sample filter)."""
    if not ys:
        return np.array([])
    y = np.concatenate(ys)
    b = np.concatenate([p[0] for p in parts])
    a = np.concatenate([p[1] for p in parts])
    k = np.concatenate([p[2] for p in parts])
    return y[np.isfinite(b) & np.isfinite(a) & (k >= 0)]


def _per_lap_means(x: np.ndarray, mask: np.ndarray, lap_id: np.ndarray, min_n: int = 50) -> np.ndarray:
    """Means of x over each contiguous run of ``mask`` within one lap (each straight of each lap), runs
    of at least min_n samples: the units whose spread gives the standard error. Per straight rather
    than per lap so that a log with one training lap still has several units."""
    return np.asarray([float(np.mean(x[idx])) for idx in _lap_runs(mask & (lap_id >= 0), lap_id, min_n)])


def _lap_runs(m: np.ndarray, lap_id: np.ndarray, min_n: int):
    """Index arrays of each contiguous run of ``m`` split by lap, runs of at least min_n samples."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], m.astype(np.int8), [0]))))
    for a, b in zip(edges[::2], edges[1::2]):
        for lid in np.unique(lap_id[a:b]):
            idx = a + np.flatnonzero(lap_id[a:b] == lid)
            if len(idx) >= min_n:
                yield idx


def _location_and_z(values: np.ndarray) -> tuple[float, float]:
    """Mean of per-lap values and its z against 0 (standard error across laps)."""
    if len(values) == 0:
        return 0.0, 0.0
    m = float(values.mean())
    if len(values) < 2:
        return m, 0.0
    se = float(values.std(ddof=1) / np.sqrt(len(values)))
    return m, (abs(m) / se if se > 0 else float("inf"))


# ----------------------------------------------------------------------------- gyro bias
@register
class GyroBias(Cause):
    name = "gyro_bias"
    source = "log+observer"
    summary = "a constant offset on one rate gyro"
    signature = ("mean gyro reading on straights (selected by GPS course rate, not by the gyros) differs "
                 "from zero consistently lap after lap; on a straight the true body rates average to zero")
    extension = "augmented constant bias on that axis (subtract it from the reading / a bias state)"
    gain_metric = "RMSE of the gyro on held-out straights (ideal 0 mean), before and after removing the bias"

    def candidates(self, ctx: Context) -> list[Candidate]:
        out = []
        thr = ctx.settings.practical.gyro_bias_radps
        def reading(lc, axis, ch):
            """The gyro minus what it should read on a straight: 0 for roll and pitch; for yaw the GPS
            course rate (the yaw rate of the path; removes the slow yaw of straights that are not
            quite straight, which otherwise dominates the spread of the per-straight means)."""
            x = lc.log[ch]
            if axis == "z":
                cr = lc.cache.get("gps_course_rate")
                if cr is None:
                    cr = gps_course_rate(lc.log)
                    lc.cache["gps_course_rate"] = cr
                if cr is not None:
                    x = x - np.where(np.isfinite(cr), cr, 0.0)
            return x

        for axis in ("x", "y", "z"):
            ch = f"w{axis}_radps"
            vals = []
            for lc in ctx.logs:
                if ch in lc.log.columns:
                    vals.append(_per_lap_means(reading(lc, axis, ch), lc.straight & lc.train, lc.lap_id))
            if not vals:
                continue
            b, z = _location_and_z(np.concatenate(vals))
            if z < 3.0:
                continue
            parts = []
            for lc in ctx.logs:
                if ch not in lc.log.columns:
                    continue
                m = lc.straight & lc.held
                x = reading(lc, axis, ch)[m]
                parts.append((x, x - b, lc.block[m]))
            eb, ea, blk = _pool(parts)
            how = ", ".join(sorted({lc.straight_how for lc in ctx.logs}))
            out.append(Candidate(self.name, {"axis": axis, "radps": b},
                                 f"{ch} averages {b:+.4f} rad/s on straights ({how}), z = {z:.1f} across training "
                                 f"{ctx.units()}", [ch], z, abs(b) >= thr, eb, ea, blk, unit="rad/s"))
        return out


# ----------------------------------------------------------------------------- wheel radius
@register
class WheelRadiusError(Cause):
    name = "wheel_radius_error"
    source = "log+observer"
    summary = "a wheel's true rolling radius differs from nominal (wear, pressure)"
    signature = ("in steady straight riding (no drive or brake slip) the ratio of the two wheels' road speeds "
                 "departs from 1, and the GPS speed says which wheel is off")
    extension = "rolling-radius scale of that wheel (true radius / nominal), a sensor-model correction"
    gain_metric = ("RMSE of that wheel's road speed against the other wheel's on held-out steady straights "
                   "(m/s); with the observer, against the GPS-anchored v (1 + kappa) / R_e on upright drive")

    def candidates(self, ctx: Context) -> list[Candidate]:
        # lap riding has few steady straights: the observer-based estimate (slip removed by its MF 6.2,
        # speed anchored by GPS) works on upright drive too (causes_wheel.py); the pipeline keeps the
        # candidate of a wheel with the larger held-out gain
        from observer.discovery.causes_wheel import radius_candidates
        return self._steady_straights(ctx) + radius_candidates(ctx, self)

    def _steady_straights(self, ctx: Context) -> list[Candidate]:
        s = ctx.settings
        ratios, gps = [], {"front": [], "rear": []}
        steadies = {}
        for lc in ctx.logs:
            lg = lc.log
            if not lg.has("wheel_front_radps", "wheel_rear_radps"):
                continue
            st = steady_mask(lg, s, lc.straight)
            vf, vr = wheel_speed_mps(lg, s, "front"), wheel_speed_mps(lg, s, "rear")
            steadies[lc.index] = (st, vf, vr)
            m = st & lc.train & (vf > 5) & (vr > 5)
            ratios.append(_per_lap_ratio(vr, vf, m, lc.lap_id))
            if "gps_speed_mps" in lg.columns:
                for w, v in (("front", vf), ("rear", vr)):
                    gps[w].append(_per_lap_ratio(lg["gps_speed_mps"], v, m, lc.lap_id))
        if not ratios:
            return []
        r = np.concatenate(ratios)
        if len(r) >= 3:
            rho, z = _location_and_z(np.log(r))   # log(v_r / v_f)
            g = {w: float(np.median(np.concatenate(v))) if v and len(np.concatenate(v)) else float("nan")
                 for w, v in gps.items()}
        else:
            # lap riding with no steady straights (full throttle or braking on every straight): the radius
            # is not separable from drive slip here. (A regression of the ratio on ax to its intercept was
            # tried: rear 0.978 for a planted 0.99 and a false rear 0.986 on a fork-offset log, seed 5.)
            return []
        if not np.isfinite(z) or z < 3.0:
            return []
        # rear radius scale s_r: v_r = v / s_r -> v_r/v_f = 1/s_r ; front: v_r/v_f = s_f
        if np.isfinite(g["front"]) and np.isfinite(g["rear"]):
            wheel = "front" if abs(g["front"] - 1) > abs(g["rear"] - 1) else "rear"
            how = f"GPS/wheel speed: front {g['front']:.4f}, rear {g['rear']:.4f}"
        else:
            wheel = "rear" if rho < 0 else "front"
            how = "no GPS: attributed to the wheel that reads fast"
        scale = float(np.exp(rho)) if wheel == "front" else float(np.exp(-rho))
        other = "rear" if wheel == "front" else "front"
        parts, ys = [], []
        for lc in ctx.logs:
            if lc.index not in steadies:
                continue
            st, vf, vr = steadies[lc.index]
            v = {"front": vf, "rear": vr}
            m = st & lc.held & (vf > 5) & (vr > 5)
            parts.append((v[wheel][m] - v[other][m], v[wheel][m] * scale - v[other][m], lc.block[m]))
            ys.append(v[other][m])
        eb, ea, blk = _pool(parts)
        return [Candidate(self.name, {"wheel": wheel, "scale": scale},
                          f"rear/front road-speed ratio {np.exp(rho):.4f} on steady straights (z = {z:.1f}); {how}",
                          [f"wheel_{wheel}_radps"], z, abs(scale - 1) >= s.practical.wheel_radius_scale,
                          eb, ea, blk, unit="m/s", y_meas=_finite_like(ys, parts))]


def _per_lap_ratio(num: np.ndarray, den: np.ndarray, mask: np.ndarray, lap_id: np.ndarray,
                   min_n: int = 100) -> np.ndarray:
    """Median of the ratio num/den over each contiguous run of the masked samples within one lap (each
    steady straight of each lap, as _per_lap_means), runs of at least min_n samples."""
    m = mask & (lap_id >= 0) & (den > 0) & (num > 0)
    return np.asarray([float(np.median(num[idx] / den[idx])) for idx in _lap_runs(m, lap_id, min_n)])


# ----------------------------------------------------------------------------- channel delay
#: channels whose relative timing the log alone can check: all are (derivatives of) road/engine speed
DELAY_GROUP = ("wheel_front_radps", "wheel_rear_radps", "rpm", "shaft_rpm", "ax_mps2", "gps_speed_mps")


def _rate_signals(lc: LogContext, ctx: Context) -> tuple[dict[str, np.ndarray], np.ndarray, dict[str, np.ndarray]]:
    """z_c = d/dt ln(speed_c) (speed channels) or ax / v (accelerometer), all filtered alike (zero
    phase), a common validity mask, and each channel's intrinsic lag (pulse timing, GPS latency)."""
    lg, s = lc.log, ctx.settings
    fs = lg.fs_hz
    nom = s.nominal
    vref = wheel_speed_mps(lg, s, "rear") if "wheel_rear_radps" in lg.columns else lg["gps_speed_mps"]
    mask = lowpass(vref, 1.0, fs) > 8.0
    z, lag = {}, {}
    teeth = {"wheel_front_radps": nom.wheel_pulses_front, "wheel_rear_radps": nom.wheel_pulses_rear,
             "rpm": nom.crank_teeth, "shaft_rpm": nom.shaft_teeth}
    for c in DELAY_GROUP:
        if c not in lg.columns:
            continue
        x = lg[c]
        if c == "ax_mps2":
            zc = lowpass(x, 5.0, fs) / np.maximum(lowpass(vref, 5.0, fs), 5.0)
            lag[c] = 0.0
        elif c == "gps_speed_mps":
            continue   # 10 Hz held: too coarse for sample-level timing; left to the observer hook
        else:
            zc = derivative(np.log(np.maximum(lowpass(x, 5.0, fs), 1.0)), fs, 0.1)
            omega = x * (2 * np.pi / 60.0 if c.endswith("rpm") else 1.0)
            # a pulse channel reads 0 until its second edge and after a stop: the step into and out of
            # 0 would dominate every cross-correlation, so 0.5 s either side of any dropout is excluded
            alive = _erode(omega > 1.0, int(0.5 * fs))
            zc = np.where(alive, zc, np.nan)
            valid = mask & alive
            # the lag that matters is where the rate signal has its energy (speed changes, often at low
            # speed with long pulse periods): weight the pulse period by z^2
            if valid.any():
                period = 2 * np.pi / (teeth[c] * omega[valid])
                w = zc[valid] ** 2
                lag[c] = float(nom.pulse_lag_periods * (np.sum(w * period) / np.sum(w) if np.sum(w) > 0 else period.mean()))
            else:
                lag[c] = 0.0
        z[c] = zc
    if "rpm" in z and "shaft_rpm" in lg.columns:
        # engine coupled to the gearbox only with the clutch engaged: ratio steady, in gear
        # (5 % tolerance on the ratio: a delay of the rpm channel itself moves the ratio by tau d(ln v)/dt,
        # ~1 %, and must not be masked away; gear changes and a pulled clutch move it by 10-30 %)
        lr = np.log(np.maximum(lg["rpm"], 1.0) / np.maximum(lg["shaft_rpm"], 1.0))
        steady = np.abs(lr - lowpass(lr, 0.5, fs)) < 0.05
        if "gear" in lg.columns:
            steady &= lg["gear"] >= 1
            change = np.r_[False, np.diff(lg["gear"]) != 0]
            steady &= ~(np.convolve(change.astype(float), np.ones(int(0.6 * fs) | 1), mode="same") > 0)
        z["rpm"] = np.where(_erode(min_duration(steady, int(0.5 * fs)), int(0.2 * fs)), z["rpm"], np.nan)
    return z, mask, lag


def _front_free_rolling(lc: LogContext, ctx: Context) -> np.ndarray | None:
    """Front wheel rolling freely at speed: front brake off (with 0.3 s margin), above 8 m/s."""
    lg, s = lc.log, ctx.settings
    if "wheel_front_radps" not in lg.columns:
        return None
    m = lowpass(wheel_speed_mps(lg, s, "front"), 1.0, lc.fs_hz) > 8.0
    if "brake_front_bar" in lg.columns:
        on = lg["brake_front_bar"] >= s.segments.brake_off_bar
        k = int(0.3 * lc.fs_hz)
        on = np.convolve(on.astype(float), np.ones(2 * k + 1), mode="same") > 0
        m &= ~on
    return m


def gps_speed_lag(lc: LogContext, ctx: Context, mask: np.ndarray) -> tuple[float, float, int] | None:
    """Lag L of gps_speed_mps behind the front wheel's road speed: at each fix arrival t_k (the held
    value changes), v_gps(t_k) = v(t_k - L); L by golden section on the squared mismatch over the masked
    fixes. The front wheel (pulse-lag compensated) rolls freely whenever its brake is off, so drive slip
    (which grows with acceleration and would mimic a lag) does not enter. Returns (L, rms, fixes)."""
    lg, s = lc.log, ctx.settings
    if not lg.has("gps_speed_mps", "wheel_front_radps", "wheel_rear_radps"):
        return None
    from observer.discovery.signals import pulse_compensated_speed
    g = lg["gps_speed_mps"]
    k = np.flatnonzero(np.r_[False, np.diff(g) != 0])
    k = k[mask[k]]
    if len(k) < 30:
        return None
    v = lowpass(pulse_compensated_speed(lg, s, "front"), 5.0, lc.fs_hz)
    t = lg.t_s
    f = lambda L: float(np.mean((g[k] - np.interp(t[k] - L, t, v)) ** 2))
    res = golden_section(f, 0.0, 0.5, tol=1e-4, passes=60)
    return res.x, float(np.sqrt(res.fx)), len(k)


@register
class ChannelDelay(Cause):
    name = "channel_delay"
    source = "log+observer"
    summary = "one channel's signal path is late by a fixed time"
    signature = ("cross-correlation lag between channels that should be synchronous (wheel speeds, engine "
                 "and gearbox-shaft speed as d ln(speed)/dt, longitudinal acceleration as ax/v), after removing "
                 "each pulse-timed channel's own lag (one pulse period); the delayed channel is the one whose "
                 "lag all partners agree on (median over partners). Other channels: innovations.py")
    extension = "a delay in the sensor model of that channel (read the channel that much earlier)"
    gain_metric = "RMSE of the channel's rate signal against its partners' mean, held-out laps, before/after the shift"

    def candidates(self, ctx: Context) -> list[Candidate]:
        return self._speed_group(ctx) + self._gps(ctx)

    def _gps(self, ctx: Context) -> list[Candidate]:
        """gps_speed_mps against the wheels: lag beyond the nominal GPS latency (+ half a tick of arrival
        quantisation), per training lap; a candidate if consistent across laps."""
        s = ctx.settings
        nominal = s.nominal.gps_latency_s + 0.5 / ctx.logs[0].fs_hz
        per_lap, masks = [], {}
        for lc in ctx.logs:
            st = _front_free_rolling(lc, ctx)
            if st is None:
                continue
            masks[lc.index] = st
            for lp in lc.laps:
                if lp.complete and lc.train[lp.i_start]:
                    m = np.zeros(lc.log.n, dtype=bool)
                    m[lp.i_start:lp.i_end] = st[lp.i_start:lp.i_end]
                    r = gps_speed_lag(lc, ctx, m)
                    if r is not None:
                        per_lap.append(r[0])
        if len(per_lap) < 2:
            return []
        d, z = _location_and_z(np.asarray(per_lap) - nominal)
        if z < 3.0 or d <= 0:
            return []
        parts = []
        t_all = []
        for lc in ctx.logs:
            if lc.index not in masks:
                continue
            lg = lc.log
            from observer.discovery.signals import pulse_compensated_speed
            v = lowpass(pulse_compensated_speed(lg, s, "front"), 5.0, lc.fs_hz)
            g = lg["gps_speed_mps"]
            k = np.flatnonzero(np.r_[False, np.diff(g) != 0])
            k = k[masks[lc.index][k] & lc.held[k]]
            t = lg.t_s
            parts.append((g[k] - np.interp(t[k] - nominal, t, v), g[k] - np.interp(t[k] - nominal - d, t, v),
                          lc.block[k]))
            t_all.append(k)
        eb, ea, blk = _pool(parts)
        return [Candidate(self.name, {"channel": "gps_speed_mps", "s": d},
                          f"gps_speed_mps lags the wheels' road speed by {1e3 * (d + nominal):.1f} ms, "
                          f"{1e3 * d:.1f} ms more than the nominal GPS latency (z = {z:.1f} over training laps)",
                          ["gps_speed_mps"], z, d >= s.practical.delay_s, eb, ea, blk, unit="m/s")]

    def _speed_group(self, ctx: Context) -> list[Candidate]:
        per_pair: dict[tuple[str, str], list[float]] = {}
        sigs = {}
        for lc in ctx.logs:
            z, mask, lag = _rate_signals(lc, ctx)
            sigs[lc.index] = (z, mask, lag)
            names = list(z)
            fs = lc.fs_hz
            # timing needs events to align (throttle, brakes, gear changes): the rate signal's content
            # above 0.5 Hz; a coast-down's smooth ramp has none (~0.002 1/s against ~0.05 1/s on a lap)
            active = {c: np.nan_to_num(highpass(np.nan_to_num(z[c]), 0.5, fs)) for c in names}
            for i, a in enumerate(names):
                for b in names[i + 1:]:
                    m = mask & lc.train & np.isfinite(z[a]) & np.isfinite(z[b])
                    if m.sum() < 5 * fs:
                        continue
                    act = ctx.settings.segments.delay_min_rate_activity_per_s
                    if np.std(active[a][m]) < act or np.std(active[b][m]) < act:
                        continue
                    # least-squares shift on the valid samples, evaluated at 200 Hz (z is low-passed at 5 Hz)
                    q = 4
                    d, rho, se = estimate_shift_s(z[a][::q], z[b][::q], fs / q, 0.25, mask=m[::q], step_s=0.0025,
                                                  bandwidth_hz=5.0)
                    if rho < 0.3 or se > 0.002:      # nothing to align (a smooth coast-down ramp): no estimate
                        continue
                    d -= lag[b] - lag[a]
                    per_pair.setdefault((a, b), []).append(d)
        if not per_pair:
            return []
        chans = sorted({c for p in per_pair for c in p})
        tau, spread = {}, {}
        for c in chans:
            est = []
            for (a, b), ds in per_pair.items():
                if c == b:
                    est.append(np.mean(ds))
                elif c == a:
                    est.append(-np.mean(ds))
            if est:
                tau[c] = float(np.median(est))
                spread[c] = float(np.std(est)) if len(est) > 1 else 0.0
        if len(chans) >= 3:
            c_star = max(tau, key=lambda c: abs(tau[c]))
        else:   # one pair: the lagging channel is the delayed one (a delay cannot run ahead)
            c_star = max(tau, key=lambda c: tau[c])
        d = tau[c_star]
        fs0 = ctx.logs[0].fs_hz
        score = abs(d) * fs0 / (1.0 + spread[c_star] * fs0)
        if abs(d) * fs0 < 1.0 or d <= 0:
            return []
        parts = []
        for lc in ctx.logs:
            z, mask, lag = sigs[lc.index]
            if c_star not in z:
                continue
            partners = [c for c in z if c != c_star]
            if not partners:
                continue
            t = lc.log.t_s

            def advanced(x, by):
                """x read ``by`` seconds later (NaN where that leaves the record or x is undefined)."""
                y = np.interp(t + by, t, np.nan_to_num(x), right=np.nan)
                y[np.interp(t + by, t, np.isfinite(x).astype(float)) < 0.999] = np.nan
                return y

            # every channel with its own pulse lag removed (the nominal sensor model); the extension
            # adds the fitted delay d to the delayed channel's model
            with np.errstate(invalid="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)   # no partner defined here: NaN, dropped
                ref = np.nanmean(np.vstack([advanced(z[c], lag[c]) for c in partners]), axis=0)
            zc = advanced(z[c_star], lag[c_star])
            shifted = advanced(z[c_star], lag[c_star] + d)
            m = mask & lc.held & np.isfinite(zc) & np.isfinite(shifted) & np.isfinite(ref)
            parts.append((zc[m] - ref[m], shifted[m] - ref[m], lc.block[m]))
        eb, ea, blk = _pool(parts)
        others = ", ".join(f"{c} {1e3 * tau[c]:+.1f} ms" for c in chans if c != c_star)
        return [Candidate(self.name, {"channel": c_star, "s": d},
                          f"{c_star} lags its synchronous partners by {1e3 * d:.1f} ms (median over partners, "
                          f"pulse lag removed; others: {others})", [c_star], score,
                          abs(d) >= ctx.settings.practical.delay_s, eb, ea, blk, unit="1/s")]


# ----------------------------------------------------------------------------- stroke sensor offset
@register
class StrokeSensorOffset(Cause):
    name = "stroke_sensor_offset"
    source = "log+observer"
    summary = "a stroke sensor zeroed wrongly or its bracket slipped"
    signature = ("steer_stroke_mm: the mean on straights departs from the straight-ahead zero (log only); "
                 "fork_mm, rear_stroke_mm: a constant innovation on the suspension channels (observer: the "
                 "straight-line sag depends on load and aero, so the log alone has no reference)")
    extension = "a constant offset in that channel's sensor model"
    gain_metric = "RMSE of the channel against its reference on held-out straights (mm)"

    def candidates(self, ctx: Context) -> list[Candidate]:
        ch = "steer_stroke_mm"
        ref = ctx.settings.nominal.steer_stroke_straight_mm
        vals = [_per_lap_means(lc.log[ch] - ref, lc.straight & lc.train, lc.lap_id)
                for lc in ctx.logs if ch in lc.log.columns]
        if not vals:
            return []
        off, z = _location_and_z(np.concatenate(vals))
        if z < 3.0:
            return []
        parts = []
        for lc in ctx.logs:
            if ch in lc.log.columns:
                m = lc.straight & lc.held
                e = lc.log[ch][m] - ref
                parts.append((e, e - off, lc.block[m]))
        eb, ea, blk = _pool(parts)
        return [Candidate(self.name, {"channel": ch, "mm": off},
                          f"{ch} reads {off:+.2f} mm on straights (z = {z:.1f}, expected {ref:g} mm straight ahead)",
                          [ch], z, abs(off) >= ctx.settings.practical.stroke_offset_mm, eb, ea, blk, unit="mm")]


# ----------------------------------------------------------------------------- IMU engine vibration
IMU_CHANNELS = ("ax_mps2", "ay_mps2", "az_mps2", "wx_radps", "wy_radps", "wz_radps")


@register
class ImuEngineVibration(Cause):
    name = "imu_engine_vibration"
    summary = "the IMU bracket vibrates with the engine (4.6): order 0.5 and 1 lines following rpm"
    signature = ("order lines at 0.5 and 1 (computed order tracking, windows of 64 revolutions, SNR over the "
                 "off-order floor) present across the rpm range on the training laps; a fixed-frequency tone "
                 "is not an order")
    extension = ("rpm-tracking notches at the detected orders (4.6: two notches, orders 1 and 0.5), at the "
                 "folded frequency where an order aliases")
    gain_metric = ("RMSE of the channel above the dynamics band (high-pass 20 Hz) on held-out laps, before and "
                   "after the notches; the low-frequency bracket error is reported, not removed (4.6)")

    def candidates(self, ctx: Context) -> list[Candidate]:
        s = ctx.settings
        found: dict[str, dict[float, tuple[float, float, float]]] = {}
        tracks: dict[tuple[str, float], list] = {}
        for lc in ctx.logs:
            lg = lc.log
            if "rpm" not in lg.columns:
                continue
            for lp in lc.laps:
                if not (lp.complete and lc.train[lp.i_start]):
                    continue
                sl = slice(lp.i_start, lp.i_end)
                dm = Demodulator(lg.t_s[sl], lg["rpm"][sl])
                for ch in IMU_CHANNELS:
                    if ch in lg.columns:
                        for o in (0.5, 1.0):
                            tracks.setdefault((ch, o), []).append(
                                track_order(lg[ch][sl], lg.t_s[sl], lg["rpm"][sl], o, fs_hz=lc.fs_hz, demod=dm))
        for (ch, o), trs in tracks.items():
            rpm_w = np.concatenate([t.rpm for t in trs])
            amp = np.concatenate([t.amplitude for t in trs])
            snr = np.concatenate([t.snr for t in trs])
            if len(amp) < 8:
                continue
            det = snr > s.practical.order_snr
            cov = float(det.mean())
            span_all = float(np.ptp(rpm_w))
            span = float(np.ptp(rpm_w[det]) / span_all) if det.sum() >= 2 and span_all > 0 else 0.0
            if cov >= s.practical.order_coverage and span >= 0.5:
                found.setdefault(ch, {})[o] = (cov, _amplitude_at(rpm_w, amp, VIBRATION_RPM_REF), float(np.median(snr)))
        if not found:
            return []
        # primary channel: the strongest 0.5-order line relative to its floor
        primary = max(found, key=lambda c: max(v[2] for v in found[c].values()))
        orders = sorted({o for v in found.values() for o in v})
        params = _vibration_parameters(found, tracks)
        params.update(_bracket_lf_error(ctx, params))
        parts = []
        plots = {}
        for lc in ctx.logs:
            lg = lc.log
            if primary not in lg.columns:
                continue
            fs = lc.fs_hz
            x = lg[primary]
            xn = rpm_notch(x, lg.t_s, lg["rpm"], orders=orders, fs_hz=fs)
            hb, ha = highpass(x, 20.0, fs), highpass(xn, 20.0, fs)
            m = lc.held & (lg["rpm"] > 3000)
            parts.append((hb[m], ha[m], lc.block[m]))
            if not plots:
                plots = {"channel": primary, "log": lc.index, "x": x, "x_notched": xn}
        eb, ea, blk = _pool(parts)
        cover = "; ".join(f"{c}: " + ", ".join(f"order {o:g} in {100 * v[0]:.0f} % of windows, "
                                               f"{v[1]:.3g} at {VIBRATION_RPM_REF:.0f} rpm"
                                               for o, v in sorted(found[c].items())) for c in found)
        score = max(v[2] for lines in found.values() for v in lines.values())
        return [Candidate(self.name, params, f"engine-order lines: {cover}", sorted(found), score, True,
                          eb, ea, blk, unit=("m/s^2" if primary.endswith("mps2") else "rad/s"), plots=plots)]


def _amplitude_at(rpm_w: np.ndarray, amp: np.ndarray, rpm_ref: float, half_band: float = 750.0) -> float:
    """Line amplitude near rpm_ref: median of windows within +-half_band rpm, else a log-log fit."""
    near = np.abs(rpm_w - rpm_ref) <= half_band
    if near.sum() >= 3:
        return float(np.median(amp[near]))
    ok = amp > 0
    if ok.sum() >= 3 and np.ptp(np.log(rpm_w[ok])) > 0:
        k, c = np.polyfit(np.log(rpm_w[ok]), np.log(amp[ok]), 1)
        return float(np.exp(c + k * np.log(rpm_ref)))
    return float(np.median(amp)) if len(amp) else 0.0


def _transmissibility(f_hz, fn_hz, zeta):
    """Bracket transmissibility |H(f)| of a single-degree-of-freedom mount (base excitation)."""
    u = np.asarray(f_hz, float) / fn_hz
    return 1.0 / np.sqrt((1 - u * u) ** 2 + (2 * zeta * u) ** 2)


def _imu_average_gain(f_hz, internal_hz: float = 1600.0):
    """|H| of the IMU's two-sample average at its internal 1600 Hz rate (6.6.4): |cos(pi f / 1600)|."""
    return np.abs(np.cos(np.pi * np.asarray(f_hz, float) / internal_hz))


def fit_bracket_model(rpm05, a05, rpm1, a1, rpm_ref: float = VIBRATION_RPM_REF) -> dict | None:
    """Fit the line amplitudes of one axis to the bracket model of 4.6 (the form firmware_sim uses):

        A_o(rpm) = amp w_o (rpm/rpm_ref)^p |H(o rpm/60)| / |H(o rpm_ref/60)| g(o rpm/60),  w_0.5 = 1

    (source amplitude ~ rpm^p, bracket resonance fn, zeta; g the IMU's 2-sample averaging) by least
    squares on log amplitudes. Returns amp at rpm_ref, p, fn, zeta, w_1, or None if it does not fit."""
    from scipy.optimize import least_squares
    r05, y05 = np.asarray(rpm05, float), np.log(np.maximum(a05, 1e-12))
    r1, y1 = np.asarray(rpm1, float), np.log(np.maximum(a1, 1e-12))
    if len(r05) < 6:
        return None

    def model(x, r, order):
        la, pexp, fn, zeta, lw1 = x
        f, fref = order * r / 60.0, order * rpm_ref / 60.0
        out = (la + pexp * np.log(r / rpm_ref) + np.log(_transmissibility(f, fn, zeta))
               - np.log(_transmissibility(fref, fn, zeta)) + np.log(np.maximum(_imu_average_gain(f), 1e-6)))
        return out + (lw1 if order == 1.0 else 0.0)

    def resid(x):
        r = [model(x, r05, 0.5) - y05]
        if len(r1) >= 3:
            r.append(model(x, r1, 1.0) - y1)
        return np.concatenate(r)

    fn0 = 0.5 * r05[np.argmax(y05)] / 60.0
    x0 = [float(np.median(y05)), 2.0, float(np.clip(fn0, 25.0, 390.0)), 0.1, np.log(0.5)]
    lo, hi = [-20, 0.0, 20.0, 0.005, -8.0], [20, 10.0, 400.0, 1.0, 3.0]
    best = None
    for fn_start in (x0[2], 60.0, 150.0, 300.0):
        x0[2] = fn_start
        try:
            sol = least_squares(resid, x0, bounds=(lo, hi), loss="soft_l1", f_scale=0.2)
        except ValueError:
            continue
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None or not best.success:
        return None
    # without a resonance peak inside the rpm range, (p, fn, zeta) trade off (above fn |H| ~ f^-2);
    # prefer the plain power law (a very stiff bracket) unless the resonance explains clearly more
    stiff = least_squares(lambda x: resid([x[0], x[1], 1e5, 0.1, x[2]]), [x0[0], 2.0, np.log(0.5)],
                          bounds=([-20, 0.0, -8.0], [20, 10.0, 3.0]), loss="soft_l1", f_scale=0.2)
    rms_best = float(np.sqrt(np.mean(best.fun ** 2)))
    rms_stiff = float(np.sqrt(np.mean(stiff.fun ** 2)))
    if stiff.success and rms_stiff <= 1.1 * rms_best + 0.005:
        la, pexp, lw1 = stiff.x
        out = {"amp_mps2": float(np.exp(la)), "rpm_exponent": float(pexp), "rms_log_error": rms_stiff}
    else:
        la, pexp, fn, zeta, lw1 = best.x
        out = {"amp_mps2": float(np.exp(la)), "rpm_exponent": float(pexp), "bracket_hz": float(fn),
               "bracket_zeta": float(zeta), "rms_log_error": rms_best}
    out["order1_ratio"] = float(np.exp(lw1)) if len(r1) >= 3 else 0.0
    return out


def _line_level(rpm: np.ndarray, p: dict) -> np.ndarray:
    """Normalised 0.5-order line amplitude (1 at rpm_ref) from the fitted bracket model."""
    r = np.maximum(np.asarray(rpm, float), 1.0)
    rr = p["rpm_ref"]
    lvl = (r / rr) ** p.get("rpm_exponent", 2.0)
    if "bracket_hz" in p:
        lvl = lvl * _transmissibility(0.5 * r / 60, p["bracket_hz"], p["bracket_zeta"]) / \
            _transmissibility(0.5 * rr / 60, p["bracket_hz"], p["bracket_zeta"])
    return lvl


def _first_order_lag(x: np.ndarray, tau_s: float, fs: float) -> np.ndarray:
    from scipy.signal import lfilter
    k = 1.0 - np.exp(-1.0 / (fs * tau_s))
    return lfilter([k], [1.0, -(1.0 - k)], x, zi=[(1.0 - k) * x[0]])[0]


def _bracket_lf_error(ctx: Context, p: dict) -> dict:
    """The low-frequency error that notches do not remove (4.6, Fig. 4.17: z reads low, y high at high
    rpm): regress the low-passed accelerometer against its kinematic surrogate (4.6: a_c = v omega,
    a_r = sqrt(g^2 + a_c^2); a'_z = sqrt(a_r^2 - a_y^2) with a_y ~ 0 for the balanced bike) on
    lag_tau(level^2), level the fitted line amplitude (1 at rpm_ref); tau by golden section.
    Returns lf_z_mps2, lf_y_mps2 (the offsets at rpm_ref) and lf_tau_s, or {} without the inputs."""
    if "amp_mps2" not in p:
        return {}
    g = ctx.settings.nominal.gravity_mps2
    rows = []
    for lc in ctx.logs:
        lg = lc.log
        if not lg.has("rpm", "az_mps2", "ay_mps2", "wy_radps", "wz_radps", "wheel_front_radps"):
            continue
        fs = lc.fs_hz
        v = lowpass(wheel_speed_mps(lg, ctx.settings, "front"), 2.0, fs)
        yaw = np.hypot(lowpass(lg["wy_radps"], 2.0, fs), lowpass(lg["wz_radps"], 2.0, fs))
        az_ref = np.sqrt(g * g + (v * yaw) ** 2)
        roll_proxy = np.arctan(v * lowpass(lg["wz_radps"], 2.0, fs) / g)
        level2 = _line_level(lowpass(lg["rpm"], 5.0, fs), p) ** 2
        m = lc.train & (v > 8.0)
        rows.append((fs, m, lowpass(lg["az_mps2"], 2.0, fs) - az_ref, lowpass(lg["ay_mps2"], 2.0, fs), roll_proxy, level2))
    if not rows:
        return {}

    def fit(tau):
        ez, ey, X = [], [], []
        for fs, m, rz, ry, roll, l2 in rows:
            z = _first_order_lag(l2, tau, fs)
            thin = slice(None, None, max(1, int(fs / 50)))
            X.append(np.column_stack([np.ones(m.sum()), roll[m], z[m]])[thin])
            ez.append(rz[m][thin])
            ey.append(ry[m][thin])
        X, ez, ey = np.vstack(X), np.concatenate(ez), np.concatenate(ey)
        bz, rz_, *_ = np.linalg.lstsq(X, ez, rcond=None)
        by, ry_, *_ = np.linalg.lstsq(X, ey, rcond=None)
        sse = float(np.sum((ez - X @ bz) ** 2) + np.sum((ey - X @ by) ** 2))
        return sse, bz[2], by[2]

    res = golden_section(lambda lt: fit(float(np.exp(lt)))[0], np.log(0.05), np.log(5.0), tol=0.01, passes=40)
    tau = float(np.exp(res.x))
    _, bz, by = fit(tau)
    return {"lf_z_mps2": float(bz), "lf_y_mps2": float(by), "lf_tau_s": tau}


def _vibration_parameters(found: dict, tracks: dict) -> dict:
    """Map detected lines to the simulator's parameters (firmware_sim/effects.py imu_engine_vibration):
    the z accelerometer's lines fitted to the bracket model (fit_bracket_model); the other axes as
    window-by-window amplitude ratios to z's 0.5-order line (same windows, same crank angle)."""
    def a(ch, o):
        return found.get(ch, {}).get(o, (0, 0.0, 0))[1]

    def arrays(ch, o):
        trs = tracks.get((ch, o), [])
        if not trs:
            return np.array([]), np.array([]), np.array([])
        return (np.concatenate([t.rpm for t in trs]), np.concatenate([t.amplitude for t in trs]),
                np.concatenate([t.snr for t in trs]))

    p: dict = {"rpm_ref": VIBRATION_RPM_REF}
    ref_ch = "az_mps2" if a("az_mps2", 0.5) > 0 else next((c for c in ("ay_mps2", "ax_mps2") if a(c, 0.5) > 0), None)
    if ref_ch is not None:
        r05, a05, s05 = arrays(ref_ch, 0.5)
        r1, a1, s1 = arrays(ref_ch, 1.0)
        det05, det1 = s05 > 3.0, s1 > 3.0
        fit = fit_bracket_model(r05[det05], a05[det05], r1[det1], a1[det1])
        scale = 1.0
        if fit is not None and fit["rms_log_error"] < 0.5:
            p.update({k: v for k, v in fit.items() if k != "rms_log_error"})
            p["bracket_fit_rms_log_error"] = fit["rms_log_error"]
        else:
            p["amp_mps2"] = a(ref_ch, 0.5)
            p["order1_ratio"] = a(ref_ch, 1.0) / max(a(ref_ch, 0.5), 1e-12)
        if ref_ch != "az_mps2":
            p["reference_axis"] = ref_ch
        for ch, key in (("ay_mps2", "y_ratio"), ("ax_mps2", "x_ratio"), ("wy_radps", "_gy"), ("wz_radps", "_gz"),
                        ("wx_radps", "_gx")):
            rc, ac, sc = arrays(ch, 0.5)
            if len(ac) == len(a05) and len(ac):
                both = det05 & (sc > 3.0)
                ratio = float(np.median(ac[both] / a05[both])) if both.sum() >= 5 else 0.0
            else:
                ratio = 0.0
            p[key] = ratio * scale
        g = [p.pop("_gy"), p.pop("_gz")]
        gx = p.pop("_gx")
        g = [v for v in g if v > 0]
        if g:
            p["gyro_radps"] = float(np.mean(g)) * p["amp_mps2"]
            p["gyro_x_ratio"] = gx * p["amp_mps2"] / p["gyro_radps"]
    p["lines"] = {ch: {f"order_{o:g}": v[1] for o, v in lines.items()} for ch, lines in found.items()}
    return p


# ----------------------------------------------------------------------------- coast-down drag
def _coast_samples(lc: LogContext, ctx: Context):
    """(mask, v, a_meas, heading) for freewheel coasting (signals.freewheel_mask)."""
    lg, s = lc.log, ctx.settings
    if "coast" in lc.cache:
        return lc.cache["coast"]
    if not lg.has("wheel_front_radps", "wheel_rear_radps"):
        lc.cache["coast"] = None
        return None
    m = freewheel_mask(lg, s, lc.straight)
    fs = lg.fs_hz
    v = 0.5 * (wheel_speed_mps(lg, s, "front") + wheel_speed_mps(lg, s, "rear"))
    v = lowpass(v, 2.0, fs)
    a = derivative(v, fs, 0.5)
    # drop the edges of each piece (the derivative window straddles the transition)
    m = min_duration(m, int(2.0 * fs)) & _erode(m, int(0.3 * fs))
    lc.cache["coast"] = (m, v, a)
    return lc.cache["coast"]


def _erode(m: np.ndarray, k: int) -> np.ndarray:
    if k <= 0:
        return m
    c = np.convolve(m.astype(float), np.ones(2 * k + 1), mode="same")
    return c >= 2 * k + 1 - 1e-9


def coast_deceleration(v: np.ndarray, settings, cda_scale: float = 1.0, headwind_mps: float = 0.0) -> np.ndarray:
    """Freewheel deceleration model (4.5.5, eqs. 4.3-4.7):
        m_eff a = -(1/2 rho CdA (v + w)|v + w| + c1 v + c0),   m_eff = m + I_f/R_f^2 + I_r/R_r^2
    (the wheel-inertia shear forces F = Ks I a of eq. 4.4 are the I/R^2 terms)."""
    n = settings.nominal
    u = v + headwind_mps
    f = 0.5 * n.air_density_kgpm3 * n.cda_m2 * cda_scale * u * np.abs(u) + n.mech_drag_n_per_mps * v + n.mech_drag_n
    return -f / n.effective_mass_kg


class _CoastDrag(Cause):
    group = "drag"

    def _data(self, ctx):
        rows = []
        for lc in ctx.logs:
            d = _coast_samples(lc, ctx)
            if d is None:
                continue
            m, v, a = d
            rows.append((lc, m, v, a))
        return rows

    def _fit(self, ctx, rows) -> float:
        raise NotImplementedError

    def _model(self, ctx, v, p):
        raise NotImplementedError

    def _params(self, p) -> dict:
        raise NotImplementedError

    def candidates(self, ctx: Context) -> list[Candidate]:
        rows = self._data(ctx)
        tr = [(v[m & lc.train], a[m & lc.train]) for lc, m, v, a in rows]
        if not tr or sum(len(v) for v, _ in tr) < 2 * ctx.logs[0].fs_hz:
            return []
        v_tr = np.concatenate([v for v, _ in tr])
        a_tr = np.concatenate([a for _, a in tr])
        if np.ptp(v_tr) < 5.0:
            return []   # need a speed range to separate v^2 from v terms
        p = self._fit(ctx, v_tr, a_tr)
        e0 = a_tr - self._model(ctx, v_tr, None)
        e1 = a_tr - self._model(ctx, v_tr, p)
        # signature: does the extension explain the training residual? (F-like ratio, 1 parameter)
        n_eff = max(10, len(v_tr) // int(0.5 * ctx.logs[0].fs_hz))
        rss0, rss1 = float(np.sum(e0 ** 2)), float(np.sum(e1 ** 2))
        score = n_eff * np.log(rss0 / max(rss1, 1e-300))
        if score < 9.0:
            return []
        parts, ys = [], []
        for lc, m, v, a in rows:
            mh = m & lc.held
            parts.append((a[mh] - self._model(ctx, v[mh], None), a[mh] - self._model(ctx, v[mh], p), lc.block[mh]))
            ys.append(a[mh])
        eb, ea, blk = _pool(parts)
        pr = self._params(p)
        return [Candidate(self.name, pr, self._evidence(p, len(v_tr) / ctx.logs[0].fs_hz, v_tr, score),
                          ["wheel_front_radps", "wheel_rear_radps"], score, self._practical(ctx, p),
                          eb, ea, blk, group="drag", unit="m/s^2", y_meas=_finite_like(ys, parts),
                          plots={"v": v_tr, "a": a_tr, "a_nominal": self._model(ctx, v_tr, None),
                                 "a_fitted": self._model(ctx, v_tr, p)})]


class AeroDrag(_CoastDrag):   # coast-down helper of causes_longitudinal.AeroDragBalance (registered there)
    name = "aero_drag"
    source = "log+observer"
    summary = "drag area CdA differs from the coast-down value"
    signature = ("freewheel coast-down deceleration (4.5.5: a = p v^2 + q v + r) departs from the nominal model "
                 "in its v^2 term; from the log when it has freewheel coasting (clutch pulled or neutral), "
                 "otherwise through the observer's speed innovation (innovations.py)")
    extension = "CdA scale re-estimated by linear least squares on the coast-down deceleration"
    gain_metric = "RMSE of the coast-down deceleration (m/s^2) on held-out pieces, before/after"

    def _fit(self, ctx, v, a):
        n = ctx.settings.nominal
        q = 0.5 * n.air_density_kgpm3 * n.cda_m2 * v * np.abs(v) / n.effective_mass_kg
        y = -a - (n.mech_drag_n_per_mps * v + n.mech_drag_n) / n.effective_mass_kg
        return float(np.sum(q * y) / np.sum(q * q))

    def _model(self, ctx, v, p):
        return coast_deceleration(v, ctx.settings, cda_scale=1.0 if p is None else p)

    def _params(self, p):
        return {"scale": p}

    def _practical(self, ctx, p):
        return abs(p - 1.0) >= ctx.settings.practical.cda_scale

    def _evidence(self, p, dur, v, score):
        return (f"freewheel coast-down ({dur:.0f} s, {v.min():.0f}-{v.max():.0f} m/s): CdA scale {p:.3f} "
                f"(least squares on a = -(rho CdA v^2 / 2 + Fr) / m_eff, 4.5.5), GLR {score:.0f}")


class Headwind(_CoastDrag):   # coast-down helper of causes_longitudinal.HeadwindBalance (registered there)
    name = "headwind"
    source = "log+observer"
    summary = "steady wind: aero forces act on the air-relative speed"
    signature = ("coast-down deceleration departs from nominal in its v term (drag ~ (v + w)^2 = v^2 + 2 w v + "
                 "w^2), not in its v^2 term; the two drag candidates compete and the better held-out one is kept")
    extension = "along-track wind speed w re-estimated by golden section on the coast-down residual"
    gain_metric = "RMSE of the coast-down deceleration (m/s^2) on held-out pieces, before/after"

    def _fit(self, ctx, v, a):
        f = lambda w: float(np.sum((a - coast_deceleration(v, ctx.settings, headwind_mps=w)) ** 2))
        return golden_section(f, -20.0, 20.0, tol=0.01, passes=60).x

    def _model(self, ctx, v, p):
        return coast_deceleration(v, ctx.settings, headwind_mps=0.0 if p is None else p)

    def _params(self, p):
        return {"mps": p, "from_deg": 0.0}

    def _practical(self, ctx, p):
        return abs(p) >= ctx.settings.practical.headwind_mps

    def _evidence(self, p, dur, v, score):
        return (f"freewheel coast-down ({dur:.0f} s, {v.min():.0f}-{v.max():.0f} m/s): along-track wind {p:+.2f} m/s "
                f"(golden section on the deceleration residual), GLR {score:.0f}; direction taken along the run")


# ----------------------------------------------------------------------------- observer-based causes
class _ObserverCause(Cause):
    source = "observer"


# road_grade and mass_offset: causes_longitudinal.py (log-only longitudinal force balance)


@register
class RiderLean(_ObserverCause):
    name = "rider_lean"
    source = "log+observer"
    summary = "the rider hangs off: CoM lateral offset proportional to roll (4.6, eq. 4.11)"
    signature = ("body-A CoM offset A_y from the accelerometers (eq. 4.11 plus the wheels' and crank's gyroscopic "
                 "couple) on quasi-steady cornering, regressed on roll (observer's roll estimate, or the log's "
                 "steady-turn roll reference): a slope (causes_lateral.py)")
    extension = "m_per_rad (A_y = -k roll) by least squares through the origin on the training laps"
    gain_metric = "RMSE of the low-passed ay against the steady-turn balance on held-out quasi-steady cornering (m/s^2)"

    def candidates(self, ctx: Context) -> list[Candidate]:
        from observer.discovery.causes_lateral import rider_lean_candidates
        return rider_lean_candidates(ctx)


@register
class TyreLateralGrip(_ObserverCause):
    name = "tyre_lateral_grip"
    source = "log+observer"
    summary = "a tyre's lateral grip differs: its lateral force x scale (friction, slip and camber stiffness)"
    signature = ("the observer's yaw- and roll-rate innovations, its steering (Fig. 5.14) and suspension errors in "
                 "corners, all lowered together when one tyre's lateral force is scaled in the observer")
    extension = ("that tyre's lateral-force scale re-fitted by golden section on the weighted steering, suspension "
                 "and yaw/roll-rate error of the training laps (5.4.1; causes_lateral.tyre_grip_candidates, "
                 "configs/discovery/lateral.yaml)")
    gain_metric = "weighted RMS of those channels' innovations, each normalised by its nominal RMS, on held-out laps"

    def candidates(self, ctx: Context) -> list[Candidate]:
        from observer.discovery.causes_lateral import tyre_grip_candidates
        return tyre_grip_candidates(ctx)


@register
class BrakeGain(_ObserverCause):
    name = "brake_gain"
    source = "log+observer"
    summary = "brake torque per bar differs (pads, disc temperature)"
    signature = ("the braking force balance (GPS deceleration, wheel spin-down, engine braking, drag) departs "
                 "from the nominal brake torque per bar, consistently over the training braking zones")
    extension = ("per-wheel brake torque scale by least squares on the braking and drive samples, an added-mass "
                 "nuisance pinned by the drive samples (causes_wheel.brake_candidates)")
    gain_metric = "RMSE of the braking force balance (N) in held-out braking zones"

    def candidates(self, ctx: Context) -> list[Candidate]:
        from observer.discovery.causes_wheel import brake_candidates
        return brake_candidates(ctx, self)


def list_causes() -> str:
    return "\n\n".join(c.describe() for c in REGISTRY.values()) + "\n"


def log_only_causes() -> list[Cause]:
    return [c for c in REGISTRY.values() if "log" in c.source]


# the longitudinal causes (aero_drag, headwind, mass_offset, road_grade) register themselves
from observer.discovery import causes_longitudinal  # noqa: E402,F401  (after the base classes)
