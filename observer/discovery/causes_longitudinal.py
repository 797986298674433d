"""Longitudinal plant causes from the log-only force balance (observer/discovery/longitudinal.py):
aero_drag, headwind, mass_offset, road_grade.

Each fits one physical parameter by least squares on the training laps' balance residual r (m/s^2,
longitudinal.py docstring), gated by a likelihood ratio of the fit against the nominal (GLR =
n_eff ln(RSS_0 / RSS_1), n_eff = samples / (0.5 s), since the 1 Hz low-passed residual has ~2
independent values per second), and scores the held-out laps' residual before and after:

    aero_drag    r = -(s - 1) k v|v|,                 k = rho CdA / (2 m)          -> scale s
    headwind     r = -k ((v + u)|v + u| - v|v|),       u = w_x cos(psi - psi0) + w_y sin(psi - psi0)
                 psi the GPS course, psi0 the course on the start/finish line; w_y is kept only when it
                 adds its own GLR >= the gate (a lap has few headings across the start straight's),
                 else the wind is along the start straight (from_deg = 0)  -> mps = |w|, from_deg
    mass_offset  r = -(dm / m) a                      (drive and brake forces known)  -> kg = dm
    road_grade   a_x - dv/dt = s g sin(atan(dz/ds(s_track))) + c0 + c_f fork + c_r rear
                 on the elevation profiles of the track file whose centreline the GPS track lies on
                 (configs/tracks, the road_grade effect's "profile"), the suspension terms (body pitch
                 over the road) a nuisance fitted in both the before and the after model  -> profile, scale;
                 on every upright sample of the laps above the speed (braking and throttle changes too:
                 neither the engine map nor the brakes enter; 22 s a lap against the balance's 6 s), with
                 dv/dt of the balance's GPS-anchored road speed (longitudinal.road_speed)
A grade that passes its own gate is taken out of the balance residual before aero_drag, headwind and
mass_offset fit (grade_deceleration): gravity along the road is in dv/dt but not in the drive force.

The three balance causes are alternatives for one residual (group "longitudinal": the larger
held-out gain is kept). A mass_offset finding also explains fork and rear stroke offsets of the sign
an added load gives (static sag: the strokes read more), which the observer's stroke-offset cause
reports otherwise (``explains``).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from observer.discovery.causes import AeroDrag, Candidate, Cause, Headwind, _finite_like, _pool, register
from observer.discovery.context import Context
from observer.discovery.longitudinal import LongitudinalSettings, balance, model_for
from observer.discovery.signals import derivative, lowpass, pulse_compensated_speed

GROUP = "longitudinal"


def _rows(ctx: Context, cfg: LongitudinalSettings):
    """(log context, balance) per log with training samples; a road grade that passes its own gate
    (grade_deceleration) is taken out of the residual first."""
    out = []
    for lc in ctx.logs:
        b = balance(lc, ctx.settings, cfg)
        if b is not None and (b.ok & b.train).sum() > 0:
            gd = grade_deceleration(ctx, cfg, lc)
            if gd is not None:
                b = replace(b, r=b.r - gd)
            out.append((lc, b))
    return out


def _glr(rss0: float, rss1: float, n: int, fs: float) -> float:
    n_eff = max(10.0, n / (0.5 * fs))
    return float(n_eff * np.log(rss0 / max(rss1, 1e-300)))


class _BalanceCause(Cause):
    source = "log"
    n_params = 1

    def _fit(self, ctx, rows, cfg):
        """-> (params for the model, training GLR) or None."""
        raise NotImplementedError

    def _delta(self, ctx, cfg, lc, b, p) -> np.ndarray:
        """Model change of the residual (what the extension predicts r to be), per sample."""
        raise NotImplementedError

    def candidates(self, ctx: Context) -> list[Candidate]:
        cfg = LongitudinalSettings.from_settings(ctx.settings)
        rows = _rows(ctx, cfg)
        if not rows:
            return []
        fit = self._fit(ctx, rows, cfg)
        if fit is None:
            return []
        p, score, how = fit
        if score < cfg.min_glr:
            return []
        parts, ys = [], []
        for lc, b in rows:
            m = b.ok & b.held
            d = self._delta(ctx, cfg, lc, b, p)
            parts.append((b.r[m], b.r[m] - d[m], b.block[m]))
            ys.append(b.a[m])
        eb, ea, blk = _pool(parts)
        pr = self._params(ctx, cfg, p)
        units = "laps" if all(b.unit == "laps" for _, b in rows) else "laps/pieces"
        n_tr = sum(int((b.ok & b.train).sum()) for _, b in rows)
        ev = (f"longitudinal force balance on {n_tr / rows[0][0].fs_hz:.0f} s of upright, steady training "
              f"{units}: {how}; GLR {score:.0f}")
        return [Candidate(self.name, pr, ev, ["wheel_front_radps", "ax_mps2"], score,
                          self._practical(ctx, cfg, p), eb, ea, blk, group=GROUP, unit="m/s^2",
                          y_meas=_finite_like(ys, parts))]

    @staticmethod
    def _train(rows):
        return [(lc, b, b.ok & b.train) for lc, b in rows]


def _lin_fit(xs: list[np.ndarray], ys: list[np.ndarray]):
    x, y = np.concatenate(xs), np.concatenate(ys)
    k = float(np.dot(x, y) / np.dot(x, x))
    return k, float(np.dot(y, y)), float(np.dot(y - k * x, y - k * x)), len(y)


@register
class AeroDragBalance(_BalanceCause):
    name = "aero_drag"
    summary = "drag area CdA differs from the coast-down value (rider posture, fairing)"
    signature = ("the lap's longitudinal force balance (engine map, gearing, brakes, eq. 4.5-4.7) leaves a "
                 "residual deceleration that grows as v^2 on upright riding at steady throttle or brake; on a "
                 "freewheel coast-down the 4.5.5 fit (causes.AeroDrag)")
    extension = "CdA scale by linear least squares on the training laps' balance residual"
    gain_metric = "RMSE of the balance residual (m/s^2) on held-out laps, before/after"

    def candidates(self, ctx: Context) -> list[Candidate]:
        """Lap riding: the force balance; freewheel coast-down pieces (4.5.5): causes.AeroDrag."""
        return super().candidates(ctx) + AeroDrag().candidates(ctx)

    def _x(self, cfg, b):
        return -model_for(cfg).half_rho_cda_over_m() * b.v * np.abs(b.v)

    def _fit(self, ctx, rows, cfg):
        tr = self._train(rows)
        k, rss0, rss1, n = _lin_fit([self._x(cfg, b)[m] for _, b, m in tr], [b.r[m] for _, b, m in tr])
        return 1.0 + k, _glr(rss0, rss1, n, rows[0][0].fs_hz), f"CdA scale {1 + k:.3f} (v^2 term)"

    def _delta(self, ctx, cfg, lc, b, p):
        return (p - 1.0) * self._x(cfg, b)

    def _params(self, ctx, cfg, p):
        return {"scale": float(p)}

    def _practical(self, ctx, cfg, p):
        return abs(p - 1.0) >= cfg.practical_cda_scale

    def explains(self, mine: Candidate, other: Candidate) -> bool:
        """A brake gain of the same sign: the braking force balance of brake_gain (causes_wheel.py) takes the
        nominal CdA and a mass nuisance pinned on drive samples, and a drag excess enters both (the drive
        samples read it as added mass, ~18 kg for CdA x 1.4), so the brakes seem to decelerate more per bar
        (fresh aero_drag 1.4 log: brake_gain front 1.18 beside aero_drag 1.38)."""
        if other.cause != "brake_gain":
            return False
        return bool(np.sign(other.parameters.get("scale", 1.0) - 1.0) == np.sign(mine.parameters["scale"] - 1.0))


def _wind_delta(cfg, b, wx: float, wy: float) -> np.ndarray:
    k = model_for(cfg).half_rho_cda_over_m()
    u = wx * np.cos(b.psi - b.psi0) + wy * np.sin(b.psi - b.psi0)
    va = b.v + u
    return -k * (va * np.abs(va) - b.v * np.abs(b.v))


@register
class HeadwindBalance(_BalanceCause):
    name = "headwind"
    summary = "steady wind: aero drag acts on the air-relative speed, which changes with heading round the lap"
    signature = ("the balance residual deceleration follows v cos(psi - psi_w) round the lap (2 rho CdA v w "
                 "cos / 2m): more drag into the wind, less with it")
    extension = ("wind components along and across the start/finish straight by Gauss-Newton least squares "
                 "on the training laps' residual; the cross component only when it earns its own GLR")
    gain_metric = "RMSE of the balance residual (m/s^2) on held-out laps, before/after"

    def candidates(self, ctx: Context) -> list[Candidate]:
        """Lap riding: the force balance; freewheel coast-down pieces (4.5.5): causes.Headwind."""
        return super().candidates(ctx) + Headwind().candidates(ctx)

    def _fit(self, ctx, rows, cfg):
        tr = [(lc, b, m & np.isfinite(b.psi)) for lc, b, m in self._train(rows)]
        if sum(int(m.sum()) for _, _, m in tr) == 0 or not all(np.isfinite(b.psi0) for _, b, _ in tr):
            return None
        r = np.concatenate([b.r[m] for _, b, m in tr])
        fs = rows[0][0].fs_hz

        def solve(cross: bool):
            w = np.zeros(2)
            for _ in range(8):   # Gauss-Newton on the (v + u)^2 model, numerical Jacobian
                base = np.concatenate([_wind_delta(cfg, b, w[0], w[1])[m] for _, b, m in tr])
                cols = []
                for j in range(2 if cross else 1):
                    dw = w.copy()
                    dw[j] += 0.1
                    cols.append((np.concatenate([_wind_delta(cfg, b, dw[0], dw[1])[m] for _, b, m in tr]) - base) / 0.1)
                J = np.column_stack(cols)
                step = np.linalg.lstsq(J, r - base, rcond=None)[0]
                w[:len(step)] += step
                if np.max(np.abs(step)) < 1e-3:
                    break
            e = r - np.concatenate([_wind_delta(cfg, b, w[0], w[1])[m] for _, b, m in tr])
            return w, float(np.dot(e, e))

        rss0 = float(np.dot(r, r))
        w1, rss1 = solve(False)
        w2, rss2 = solve(True)
        if _glr(rss1, rss2, len(r), fs) >= cfg.min_glr:
            w, rss, how = w2, rss2, "wind along and across the start straight"
        else:
            w, rss, how = w1, rss1, "wind along the start straight (cross component not significant)"
        mps = float(np.hypot(w[0], w[1])) if w[1] != 0 else float(w[0])
        from_deg = float(np.degrees(np.arctan2(w[1], w[0]))) if w[1] != 0 else 0.0
        return (float(w[0]), float(w[1]), mps, from_deg), _glr(rss0, rss, len(r), fs), \
            f"{how}: {mps:+.2f} m/s from {from_deg:+.0f} deg (w_x {w[0]:+.2f}, w_y {w[1]:+.2f} m/s)"

    def _delta(self, ctx, cfg, lc, b, p):
        d = _wind_delta(cfg, b, p[0], p[1])
        return np.where(np.isfinite(d), d, 0.0)

    def _params(self, ctx, cfg, p):
        return {"mps": p[2], "from_deg": p[3]}

    def _practical(self, ctx, cfg, p):
        return abs(p[2]) >= cfg.practical_headwind_mps


@register
class MassOffsetBalance(_BalanceCause):
    name = "mass_offset"
    summary = "extra mass on the main frame (fuel, ballast, a heavier rider)"
    signature = ("the balance residual is proportional to the acceleration itself: the known drive force "
                 "accelerates the bike less than the nominal mass predicts")
    extension = "added mass by linear least squares on the training laps' residual (r = -dm a / m)"
    gain_metric = "RMSE of the balance residual (m/s^2) on held-out laps, before/after"

    def _fit(self, ctx, rows, cfg):
        tr = self._train(rows)
        # identifiable only with drive: on a freewheel coast-down a follows the drag (a ~ a_cd(v)), so a
        # mass and a drag error have the same shape
        drive_s = sum(int((b.a[m] > cfg.mass_min_accel_mps2).sum()) for _, b, m in tr) / rows[0][0].fs_hz
        if drive_s < cfg.mass_min_drive_s:
            return None
        k, rss0, rss1, n = _lin_fit([-b.a[m] for _, b, m in tr], [b.r[m] for _, b, m in tr])
        kg = k * rows[0][1].m
        return kg, _glr(rss0, rss1, n, rows[0][0].fs_hz), f"added mass {kg:+.1f} kg (r = -dm a / m)"

    def _delta(self, ctx, cfg, lc, b, p):
        return -(p / b.m) * b.a

    def _params(self, ctx, cfg, p):
        return {"kg": float(p)}

    def _practical(self, ctx, cfg, p):
        return abs(p) >= cfg.practical_mass_kg

    def explains(self, mine: Candidate, other: Candidate) -> bool:
        """Static sag of an added load: the fork and rear strokes read more (positive offsets) for kg > 0."""
        if other.cause != "stroke_sensor_offset" or other.parameters.get("channel") not in ("fork_mm", "rear_stroke_mm"):
            return False
        return np.sign(other.parameters.get("mm", 0.0)) == np.sign(mine.parameters["kg"])


# ----------------------------------------------------------------------------- road grade
_TRACKS: dict[str, object] = {}


def _tracks():
    """Every track file of configs/tracks that the track reader can load (firmware_sim.track's format,
    configs/tracks/README.md)."""
    if not _TRACKS:
        try:
            from firmware_sim.track import load_track
            from observer.config import config_path
        except ImportError:
            return {}
        folder = Path(config_path("tracks", "README.md")).parent
        for p in sorted(folder.glob("*.yaml")):
            try:
                _TRACKS[str(p)] = load_track(p)
            except Exception:
                continue
    return _TRACKS


def track_distance(lc, cfg: LongitudinalSettings, latency_s: float):
    """(track, s_m per sample) for the track whose centreline the log's GPS fixes lie on, or None."""
    if "long_track" in lc.cache:
        return lc.cache["long_track"]
    from observer.discovery.laps import gps_fix_indices
    lg = lc.log
    out = None
    if lg.has("gps_lat_deg", "gps_lon_deg"):
        idx = gps_fix_indices(lg["gps_lat_deg"], lg["gps_lon_deg"])
        for tr in _tracks().values():
            if not getattr(tr, "elevation_profiles", None):
                continue
            x, y = tr.from_geodetic(lg["gps_lat_deg"][idx], lg["gps_lon_deg"][idx])[:2]
            if np.median(np.hypot(x, y)) > 5 * tr.length_m:
                continue
            s, lat = tr.project(x, y)
            if np.median(np.abs(lat)) > cfg.max_cross_track_m:
                continue
            su = np.unwrap(s * 2 * np.pi / tr.length_m) * tr.length_m / (2 * np.pi)
            out = (tr, np.interp(lg.t_s, lg.t_s[idx] - latency_s, su))
            break
    lc.cache["long_track"] = out
    return out


@register
class RoadGradeBalance(Cause):
    name = "road_grade"
    source = "log"
    summary = "the road is not flat: gravity along the grade, crests and dips"
    signature = ("the accelerometer minus the wheel's dv/dt (= g sin(grade) + body pitch) follows the grade "
                 "of an elevation profile of the track file at the GPS position along the lap")
    extension = ("profile and height scale by least squares on the training laps (suspension pitch terms "
                 "fitted alongside as a nuisance, in the before model too)")
    gain_metric = "RMSE of a_x - dv/dt (m/s^2) on held-out laps, before/after"

    def candidates(self, ctx: Context) -> list[Candidate]:
        cfg = LongitudinalSettings.from_settings(ctx.settings)
        fit = grade_fit(ctx, cfg)
        if fit is None or fit["score"] < cfg.min_glr:
            return []
        score, name, c0, c1, G, rows = fit["score"], fit["profile"], fit["c0"], fit["c1"], fit["G"], fit["rows"]
        scale = float(c1[0])
        parts, ys = [], []
        for (lc, b, td, y, n), gg in zip(rows, G):
            m = b.upright & b.held
            parts.append((y[m] - n[m] @ c0, y[m] - n[m] @ c1[1:] - scale * gg[m], b.block[m]))
            ys.append(y[m])
        eb, ea, blk = _pool(parts)
        tname = rows[0][2][0].name
        ev = (f"a_x - dv/dt against the grade of track '{tname}' profile '{name}' at the GPS position: height "
              f"scale {scale:.3f} (least squares with suspension pitch terms), GLR {score:.0f}")
        return [Candidate(self.name, {"profile": name, "scale": scale}, ev, ["ax_mps2", "wheel_front_radps"], score,
                          abs(scale) >= cfg.practical_grade_scale, eb, ea, blk, unit="m/s^2",
                          y_meas=_finite_like(ys, parts))]


def grade_fit(ctx: Context, cfg: LongitudinalSettings) -> dict | None:
    """The road-grade least squares of RoadGradeBalance (cached on the first log's cache): profile, scale
    (c1[0]), the nuisance coefficients before (c0) and after (c1[1:]), GLR score, per-log g sin(grade)
    of the profile at height scale 1 (G) and the rows; None without a track file under the GPS track."""
    if not ctx.logs:
        return None
    key = ("long_grade_fit", cfg)
    if key in ctx.logs[0].cache:
        return ctx.logs[0].cache[key]
    g = ctx.settings.nominal.gravity_mps2
    rows = []
    for lc in ctx.logs:
        b = balance(lc, ctx.settings, cfg)
        td = track_distance(lc, cfg, ctx.settings.nominal.gps_latency_s)
        if b is None or td is None or not lc.log.has("ax_mps2"):
            continue
        lg, fs = lc.log, lc.fs_hz
        v = b.v          # the balance's road speed (leaned radius, GPS-anchored: longitudinal.road_speed)
        v_ax = np.concatenate([[0.0], np.cumsum(0.5 * (lg["ax_mps2"][1:] + lg["ax_mps2"][:-1]) * np.diff(lg.t_s))])
        y = derivative(lowpass(v_ax - v, cfg.residual_lowpass_hz, fs), fs, 0.5)
        nuis = [np.ones(lg.n)]
        for ch in ("fork_mm", "rear_stroke_mm"):
            if ch in lg.columns:
                x = lowpass(lg[ch], cfg.residual_lowpass_hz, fs)
                nuis.append(x - np.mean(x[b.upright]))
        rows.append((lc, b, td, y, np.column_stack(nuis)))
    best = None
    if rows:
        profiles = sorted(set.intersection(*[set(td[0].elevation_profiles) for _, _, td, _, _ in rows]))
        fs = rows[0][0].fs_hz
        for name in profiles:
            G = [g * np.sin(np.arctan(td[0].with_elevation(name, 1.0).grade(td[1]))) for _, _, td, _, _ in rows]
            tr = [b.upright & b.train for _, b, _, _, _ in rows]
            N = np.vstack([n[m] for (_, _, _, _, n), m in zip(rows, tr)])
            X = np.column_stack([np.concatenate([gg[m] for gg, m in zip(G, tr)]), N])
            y = np.concatenate([yy[m] for (_, _, _, yy, _), m in zip(rows, tr)])
            c0 = np.linalg.lstsq(N, y, rcond=None)[0]
            c1 = np.linalg.lstsq(X, y, rcond=None)[0]
            rss0 = float(np.sum((y - N @ c0) ** 2))
            rss1 = float(np.sum((y - X @ c1) ** 2))
            score = _glr(rss0, rss1, len(y), fs)
            if best is None or score > best["score"]:
                best = {"score": score, "profile": name, "c0": c0, "c1": c1, "G": G, "rows": rows}
    ctx.logs[0].cache[key] = best
    return best


def grade_deceleration(ctx: Context, cfg: LongitudinalSettings, lc) -> np.ndarray | None:
    """-s g sin(grade) along the log (m/s^2, the balance residual a road grade leaves) when the road-grade
    fit passes its gate and practical size, else None: the balance causes take it out of their residual
    (the grade is identified from a_x - dv/dt, a signal the drag, wind and mass do not enter)."""
    fit = grade_fit(ctx, cfg)
    if fit is None or fit["score"] < cfg.min_glr or abs(fit["c1"][0]) < cfg.practical_grade_scale:
        return None
    for (lc2, *_), gg in zip(fit["rows"], fit["G"]):
        if lc2 is lc:
            return -float(fit["c1"][0]) * lowpass(gg, cfg.residual_lowpass_hz, lc.fs_hz)
    return None
