"""The observer hook: model-residual-based causes scored on the observer's innovations.

=====================================================================================================
OBSERVER HOOK (for the observer engineer, issue 7)
-----------------------------------------------------------------------------------------------------
Provide, in module ``observer.estimate`` (or register one with :func:`register_provider`), a function

    innovations_for_discovery(log_columns: dict[str, np.ndarray], config_path: str | None) -> Innovations

that runs the observer offline over one measured log (the same run as ``motobs estimate``) and returns
an :class:`Innovations` on the log's time base. Channels are named and scaled as the LOG's columns
(``wx_radps``, ``wheel_front_radps``, ``fork_mm``, ``rear_stroke_mm``, ``steer_stroke_mm``, ...): convert
q1, q2, steer, wheel speeds to the logged units at the observer's output (C-matrix) boundary so that
an offset comes out in mm and a bias in rad/s. ``rerun(params)`` re-runs the model with changed
physical parameters (keys: the simulator's effect parameters, e.g. {"tyre_lateral_grip.front.scale":
1.1} or MF names {"front.PDY1": 1.67}) and returns new Innovations; it is what the golden-section
refits (5.4.1) call. It may be None; then the physical-parameter causes report their signature only.
=====================================================================================================

Linear innovation causes (fitted here, by least squares, one regressor per channel):
    gyro_bias              nu_w        = b                      regressor 1            radps = b
    stroke_sensor_offset   nu_stroke   = c                      regressor 1            mm = c
    wheel_radius_error     nu_omega    = omega_hat (1/s - 1)    regressor omega_hat    scale = 1/(1 + beta)
    channel_delay          nu_y        = -tau d(y_hat)/dt       regressor -y_hat'      s = tau (refined by CCF)
Score: generalised likelihood ratio on training samples thinned to ~20 Hz (n_eff log RSS0/RSS1, ~chi2(1)
under H0), gate 9 (3 sigma); held-out errors before/after = nu and nu - X beta.

Physical-parameter causes (need ``rerun``): tyre_lateral_grip, rider_lean, mass_offset, brake_gain,
road_grade, aero_drag / headwind on lap data. Signature gates (PHYSICAL_SIGNATURES) pick which to refit;
:func:`refit_by_golden_section` does the 5.4.1 search on the weighted training error and returns a
Candidate whose held-out errors come from the refitted run.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from observer.discovery.causes import Candidate
from observer.discovery.context import Context, LogContext
from observer.discovery.fitting import golden_section
from observer.discovery.residuals import bin_by, estimate_delay_s

PROVIDER_MODULE = "observer.discovery.observer_provider"   # the thesis observer (issue 7) on the log
PROVIDER_FUNCTION = "innovations_for_discovery"
_PROVIDER: Callable | None = None


@dataclass
class Innovations:
    """What the observer exports for discovery, per log (module docstring)."""

    t_s: np.ndarray
    nu: dict[str, np.ndarray]                  # measured - predicted, log channel names and units
    predicted: dict[str, np.ndarray]           # predicted measurement, same keys
    variance: dict[str, np.ndarray] = field(default_factory=dict)   # innovation variance S_kk
    nis: np.ndarray | None = None              # full-vector NIS per step
    nis_dof: int = 0
    estimates: dict[str, np.ndarray] = field(default_factory=dict)  # speed_mps, roll_rad, ... (issue 6 names)
    rerun: Callable[[dict], "Innovations"] | None = None


def register_provider(fn: Callable) -> None:
    """Install the function that produces Innovations for a log (tests, or the observer at import)."""
    global _PROVIDER
    _PROVIDER = fn


def _provider() -> Callable | None:
    if _PROVIDER is not None:
        return _PROVIDER
    try:
        mod = importlib.import_module(PROVIDER_MODULE)
    except ImportError:
        return None
    return getattr(mod, PROVIDER_FUNCTION, None)


def attach_innovations(ctx: Context, config_path: str | None = None) -> list[str]:
    """Fill LogContext.innovations from the provider; returns notes for the report."""
    fn = _provider()
    if fn is None:
        return [f"observer innovations unavailable ({PROVIDER_MODULE}.{PROVIDER_FUNCTION} not found): "
                "log-only causes scored; observer-based causes not assessed"]
    notes = []
    for lc in ctx.logs:
        try:
            lc.innovations = fn(dict(lc.log.columns), config_path)
        except Exception as exc:   # the observer failing on a log must not hide the log-only findings
            notes.append(f"{lc.log.source}: observer run failed ({type(exc).__name__}: {exc}); log-only causes only")
    return notes


# ----------------------------------------------------------------------------- linear innovation causes
GYROS = {"wx_radps": "x", "wy_radps": "y", "wz_radps": "z"}
STROKES = ("fork_mm", "rear_stroke_mm", "steer_stroke_mm")
WHEELS = {"wheel_front_radps": "front", "wheel_rear_radps": "rear"}


def _glr(nu: np.ndarray, X: np.ndarray, thin: int) -> tuple[np.ndarray, float]:
    """LS coefficients of nu on X and the GLR statistic on thinned samples."""
    beta, *_ = np.linalg.lstsq(X, nu, rcond=None)
    r1 = nu - X @ beta
    rss0 = float(np.sum(nu[::thin] ** 2))
    rss1 = float(np.sum(r1[::thin] ** 2))
    n = len(nu[::thin])
    return beta, (n * np.log(rss0 / rss1) if rss1 > 0 and rss0 > 0 else 0.0)


#: observer start-up excluded from the innovation causes (initialisation transient of the filter)
SETTLE_S = 3.0


def settled(lc: LogContext) -> np.ndarray:
    """Samples after the observer's start-up transient (SETTLE_S after its first finite estimate)."""
    inn = lc.innovations
    t = lc.log.t_s
    sp = inn.estimates.get("speed_mps") if inn is not None else None
    t0 = t[np.argmax(np.isfinite(sp))] if sp is not None and np.isfinite(sp).any() else t[0]
    return t >= t0 + SETTLE_S


def on_straights(lc: LogContext) -> np.ndarray:
    """Steady straights (context.straight) after start-up: where the nominal model is closest to exact,
    so a constant offset or bias of an innovation there belongs to the sensor, not to the model's
    cornering errors (which give clean laps biased innovations of several mm and 0.01 rad/s)."""
    return lc.straight & settled(lc)


def _linear(ctx: Context, cause: str, channel: str, regressor: Callable[[LogContext], np.ndarray],
            params: Callable[[np.ndarray], dict], practical: Callable[[dict], bool], unit: str,
            where: Callable[[LogContext], np.ndarray] = settled) -> Candidate | None:
    """One-regressor LS cause on the samples ``where`` selects (training laps to fit and score,
    held-out laps to evaluate)."""
    tr_nu, tr_x, parts = [], [], []
    for lc in ctx.logs:
        inn = lc.innovations
        if inn is None or channel not in inn.nu:
            continue
        x = regressor(lc)
        ok = np.isfinite(inn.nu[channel]) & np.isfinite(x) & where(lc)
        m = lc.train & ok
        tr_nu.append(inn.nu[channel][m])
        tr_x.append(x[m])
    if not tr_nu or sum(len(v) for v in tr_nu) < 100:
        return None
    nu, x = np.concatenate(tr_nu), np.concatenate(tr_x)
    thin = max(1, int(round(ctx.logs[0].fs_hz / 20.0)))
    beta, score = _glr(nu, x[:, None], thin)
    if score < 9.0:
        return None
    p = params(beta)
    for lc in ctx.logs:
        inn = lc.innovations
        if inn is None or channel not in inn.nu:
            continue
        xr = regressor(lc)
        m = lc.held & np.isfinite(inn.nu[channel]) & np.isfinite(xr) & where(lc)
        e = inn.nu[channel][m]
        parts.append((e, e - xr[m] * beta[0], lc.block[m]))
    from observer.discovery.causes import _pool
    eb, ea, blk = _pool(parts)
    return Candidate(cause, p, f"innovation of {channel} explained by {cause} (GLR {score:.0f} on training laps)",
                     [channel], float(score), practical(p), eb, ea, blk, group=f"innovation:{channel}", unit=unit)


def _ones(lc):
    return np.ones(lc.log.n)


def innovation_candidates(ctx: Context, only: list[str] | None = None) -> list[Candidate]:
    """Linear innovation causes.

    * stroke_sensor_offset on fork_mm, rear_stroke_mm, steer_stroke_mm: the mean innovation on steady
      straights, refined through ``rerun`` (``_offset_through_rerun``): the observer's suspension
      correction pulls its state towards an offset measurement, so the prior innovation shows only part
      of the offset (2 of 3 mm on the fork); re-running with the reading corrected and solving for the
      correction that zeroes the mean training innovation recovers all of it;
    * channel_delay of a channel the observer corrects with (not of the two prediction-error channels,
      whose lag is the observer's own steering / swing-arm dynamics).
    gyro_bias and wheel_radius_error are left to their log-only causes (straights, wheel ratio + GPS):
    the observer couples channels (a fork offset moves its pitch rate, a rear radius error its road
    speed and so the front wheel's innovation), so their innovations name the wrong axis or wheel.
    """
    if not any(lc.innovations is not None for lc in ctx.logs):
        return []
    pr = ctx.settings.practical
    out: list[Candidate] = []

    def want(name):
        return only is None or name in only

    for ch in STROKES:
        if want("stroke_sensor_offset"):
            c = _linear(ctx, "stroke_sensor_offset", ch, _ones, lambda b, c_=ch: {"channel": c_, "mm": float(b[0])},
                        lambda p: abs(p["mm"]) >= pr.stroke_offset_observer_mm, "mm", where=on_straights)
            if c:
                c = _offset_through_rerun(ctx, c, ch) or c
                out.append(c)
    if want("channel_delay"):
        chans = sorted({ch for lc in ctx.logs if lc.innovations is not None for ch in lc.innovations.nu
                        if ch in lc.innovations.predicted and ch not in PREDICTION_ONLY})
        for ch in chans:
            c = _linear(ctx, "channel_delay", ch, lambda lc, c_=ch: -_ddt(lc.innovations.predicted[c_], lc.fs_hz),
                        lambda b, c_=ch: {"channel": c_, "s": float(b[0])},
                        lambda p: p["s"] >= pr.delay_s, "")
            if c:
                c.parameters["s"] = _refine_delay(ctx, ch, c.parameters["s"])
                out.append(c)
    return out


#: channels whose innovation lag is the observer's own dynamics rather than a signal-path delay: the two
#: prediction errors (not corrected with) and the fork (its suspension correction lags the measured stroke
#: by 10 ms on clean laps and 18 ms with a hanging-off rider, which passed the gain test as a "delay")
PREDICTION_ONLY = ("steer_stroke_mm", "rear_stroke_mm", "fork_mm")


def _mean_on(ctx: Context, runs: list, ch: str, mask_attr: str) -> float:
    vals = []
    for lc, inn in runs:
        m = getattr(lc, mask_attr) & on_straights(lc) & np.isfinite(inn.nu[ch])
        vals.append(inn.nu[ch][m])
    v = np.concatenate(vals) if vals else np.array([])
    return float(np.mean(v)) if len(v) else float("nan")


def _offset_through_rerun(ctx: Context, c: Candidate, ch: str) -> Candidate | None:
    """The offset b that zeroes the mean training innovation of ``ch`` on straights when the observer
    runs on the reading minus b: secant on g(b) = mean nu(b) from g(0) (nominal) and g(b0) (b0 the LS
    estimate), one more secant step if g is not yet ~0. Held-out errors: nominal innovations against
    those of the corrected run."""
    lcs = [lc for lc in ctx.logs if lc.innovations is not None and lc.innovations.rerun is not None
           and ch in lc.innovations.nu]
    if not lcs:
        return None
    key = f"stroke_sensor_offset.{ch}.mm"
    try:
        def run(b):
            return [(lc, lc.innovations.rerun({key: b})) for lc in lcs]
        b0, g0 = 0.0, _mean_on(ctx, [(lc, lc.innovations) for lc in lcs], ch, "train")
        b1 = c.parameters["mm"]
        r1 = run(b1)
        g1 = _mean_on(ctx, r1, ch, "train")
        for _ in range(2):
            if not np.isfinite(g1) or abs(g1 - g0) < 1e-9 or abs(g1) < 0.02 * abs(b1):
                break
            b0, g0, b1 = b1, g1, b1 - g1 * (b1 - b0) / (g1 - g0)
            r1 = run(b1)
            g1 = _mean_on(ctx, r1, ch, "train")
    except KeyError:
        return None
    parts = []
    for lc, inn in r1:
        m = lc.held & on_straights(lc) & np.isfinite(lc.innovations.nu[ch]) & np.isfinite(inn.nu[ch])
        parts.append((lc.innovations.nu[ch][m], inn.nu[ch][m], lc.block[m]))
    from observer.discovery.causes import _pool
    eb, ea, blk = _pool(parts)
    pr = ctx.settings.practical
    return Candidate("stroke_sensor_offset", {"channel": ch, "mm": float(b1)},
                     c.evidence + f"; observer re-run on the corrected reading: offset {float(b1):.3g} mm zeroes "
                     f"the mean training innovation on straights", [ch], c.score, abs(b1) >= pr.stroke_offset_observer_mm,
                     eb, ea, blk, group=c.group, unit="mm")


def _ddt(y: np.ndarray, fs: float) -> np.ndarray:
    return np.gradient(np.asarray(y, float)) * fs


def _refine_delay(ctx: Context, ch: str, tau0: float) -> float:
    """Delay between predicted and measured channel by cross-correlation (sub-sample), training laps."""
    ests = []
    for lc in ctx.logs:
        inn = lc.innovations
        if inn is None or ch not in inn.nu:
            continue
        y_hat = inn.predicted[ch]
        y = y_hat + inn.nu[ch]
        m = lc.train
        a = np.where(m, y_hat - y_hat[m].mean(), 0.0)
        b = np.where(m, y - y[m].mean(), 0.0)
        d, rho = estimate_delay_s(a, b, lc.fs_hz, max(2 * abs(tau0), 0.05))
        if rho > 0.3:
            ests.append(d)
    return float(np.median(ests)) if ests else tau0


# ----------------------------------------------------------------------------- physical-parameter refits
#: cause -> (innovation channel, estimate used to bin it): the binned dependence that gates a refit
PHYSICAL_SIGNATURES: dict[str, tuple[str, str]] = {
    "tyre_lateral_grip": ("steer_stroke_mm", "roll_rad"),     # Fig. 5.14: steering error vs roll
    "rider_lean": ("ay_mps2", "roll_rad"),
    "aero_drag": ("wheel_rear_radps", "speed_mps"),
    "headwind": ("wheel_rear_radps", "speed_mps"),
    "brake_gain": ("wheel_front_radps", "speed_mps"),
    "mass_offset": ("fork_mm", "speed_mps"),
}


def physical_signature(ctx: Context, cause: str) -> tuple[float, float] | None:
    """(F statistic, p) of the cause's innovation channel binned against its estimate on training laps."""
    ch, by = PHYSICAL_SIGNATURES[cause]
    xs, bs = [], []
    for lc in ctx.logs:
        inn = lc.innovations
        if inn is None or ch not in inn.nu or by not in inn.estimates:
            continue
        xs.append(inn.nu[ch][lc.train])
        bs.append(inn.estimates[by][lc.train])
    if not xs:
        return None
    thin = max(1, int(round(ctx.logs[0].fs_hz / 20.0)))
    b = bin_by(np.concatenate(xs), np.concatenate(bs), 12, decimate=thin)
    return b.f_stat, b.p_value


def refit_by_golden_section(ctx: Context, cause: str, key: str, initial: float, channels: dict[str, float],
                            *, rel_lo: float = 0.5, rel_hi: float = 1.5, tol: float = 0.05, passes: int = 6,
                            params_out: Callable[[float], dict] | None = None,
                            practical: Callable[[float], bool] | None = None) -> Candidate | None:
    """5.4.1 on the observer: minimise the weighted RMS innovation of ``channels`` ({channel: weight},
    e.g. steering and both suspensions) over the training laps by golden section in parameter ``key``
    (bracket rel_lo..rel_hi x initial, tolerance tol x |initial|, ``passes`` passes), then compare the
    held-out innovations of the nominal and refitted runs."""
    lcs = [lc for lc in ctx.logs if lc.innovations is not None and lc.innovations.rerun is not None]
    if not lcs:
        return None

    def weighted(innov_by_log, mask_attr):
        tot = 0.0
        for lc, inn in innov_by_log:
            m = getattr(lc, mask_attr)
            for ch, w in channels.items():
                if ch in inn.nu:
                    e = inn.nu[ch][m]
                    s = np.sqrt(np.mean(lc.innovations.nu[ch][m] ** 2)) or 1.0   # normalise by nominal RMS
                    tot += w * float(np.mean(e ** 2)) / s ** 2
        return tot

    runs: dict[float, list] = {}

    def run(v):
        if v not in runs:
            runs[v] = [(lc, lc.innovations.rerun({key: v})) for lc in lcs]
        return runs[v]

    lo, hi = sorted((rel_lo * initial, rel_hi * initial))
    res = golden_section(lambda v: weighted(run(v), "train"), lo, hi, tol=tol * abs(initial), passes=passes)
    best = run(res.x)
    parts = []
    for (lc, inn) in best:
        for ch in channels:
            if ch in inn.nu:
                m = lc.held
                parts.append((lc.innovations.nu[ch][m], inn.nu[ch][m], lc.block[m]))
    from observer.discovery.causes import _pool
    eb, ea, blk = _pool(parts)
    p = params_out(res.x) if params_out else {key: res.x}
    return Candidate(cause, p, f"{key} refitted by golden section ({res.passes} passes, {res.evaluations} model runs): "
                     f"{initial:g} -> {res.x:.4g}", list(channels), float(weighted(run(initial), 'train') - res.fx),
                     practical(res.x) if practical else True, eb, ea, blk, group=cause)


@dataclass(frozen=True)
class Refit:
    """One physical re-estimation through ``Innovations.rerun``: parameter ``key`` (the contract:
    "<effect>.<parameter>" or "<effect>.<wheel>.<parameter>", simulator names) searched by golden
    section on [lo, hi] (5.4.1) against the weighted training innovations of ``channels``."""

    cause: str
    key: str
    nominal: float
    lo: float
    hi: float
    channels: dict
    out: Callable[[float], dict]
    practical: Callable[[float], bool]


_SUSP = {"fork_mm": 0.5, "rear_stroke_mm": 0.5}
PHYSICAL_REFITS: tuple[Refit, ...] = tuple(
    [Refit("tyre_lateral_grip", f"tyre_lateral_grip.{w}.scale", 1.0, 0.5, 1.5,
           {"steer_stroke_mm": 1.0, **_SUSP}, (lambda x, w=w: {"wheel": w, "scale": x}), lambda x: abs(x - 1) >= 0.05)
     for w in ("front", "rear")]
    + [Refit("brake_gain", f"brake_gain.{w}.scale", 1.0, 0.5, 1.5,
             {"wheel_front_radps": 1.0, "wheel_rear_radps": 1.0}, (lambda x, w=w: {"wheel": w, "scale": x}),
             lambda x: abs(x - 1) >= 0.05) for w in ("front", "rear")]
    + [Refit("rider_lean", "rider_lean.m_per_rad", 0.0, -0.3, 0.3, {"ay_mps2": 1.0, "steer_stroke_mm": 1.0, **_SUSP},
             lambda x: {"m_per_rad": x}, lambda x: abs(x) >= 0.01),
       Refit("aero_drag", "aero_drag.scale", 1.0, 0.5, 2.0, {"wheel_front_radps": 1.0, "wheel_rear_radps": 1.0, **_SUSP},
             lambda x: {"scale": x}, lambda x: abs(x - 1) >= 0.05),
       Refit("headwind", "headwind.mps", 0.0, -10.0, 10.0, {"wheel_front_radps": 1.0, "wheel_rear_radps": 1.0},
             lambda x: {"mps": x, "from_deg": 0.0}, lambda x: abs(x) >= 1.0),
       Refit("mass_offset", "mass_offset.kg", 0.0, -30.0, 60.0, {"wheel_rear_radps": 1.0, **_SUSP},
             lambda x: {"kg": x, "x_m": 0.6, "y_m": 0.0, "z_m": 0.8}, lambda x: abs(x) >= 3.0)])

#: the groups within which physical candidates compete (one explanation per group)
REFIT_GROUP = {"aero_drag": "drag", "headwind": "drag"}


def physical_candidates(ctx: Context, only: list[str] | None = None, *, gate_p: float = 0.05,
                        passes: int = 9) -> list[Candidate]:
    """Gate each physical cause on its binned-innovation signature (PHYSICAL_SIGNATURES), then refit it
    by golden section through ``rerun``. Absolute brackets are used (nominal values can be 0), with
    ``passes`` reductions (the thesis's six passes from a 0.5-1.5 x bracket leave 8 % of it; the wider
    absolute brackets here need more)."""
    if not any(lc.innovations is not None and lc.innovations.rerun is not None for lc in ctx.logs):
        return []
    gates: dict[str, bool] = {}
    out = []
    for rf in PHYSICAL_REFITS:
        if only is not None and rf.cause not in only:
            continue
        if rf.cause not in ctx.settings.observer_refits:
            continue
        if rf.cause not in gates:
            sig = physical_signature(ctx, rf.cause)
            gates[rf.cause] = sig is not None and sig[1] < gate_p
        if not gates[rf.cause]:
            continue
        try:
            c = _refit(ctx, rf, passes)
        except KeyError:        # the provider's rerun has no such parameter
            continue
        if c is not None:
            c.group = REFIT_GROUP.get(rf.cause, rf.cause)
            out.append(c)
    return out


def _refit(ctx: Context, rf: Refit, passes: int) -> Candidate | None:
    """Golden section on the absolute bracket [lo, hi] of the Refit; held-out innovations of the nominal
    run (LogContext.innovations) against those of the refitted run."""
    lcs = [lc for lc in ctx.logs if lc.innovations is not None and lc.innovations.rerun is not None]
    runs: dict[float, list] = {}

    def run(v):
        if v not in runs:
            runs[v] = [(lc, lc.innovations.rerun({rf.key: v})) for lc in lcs]
        return runs[v]

    def weighted(v, mask_attr="train"):
        tot = 0.0
        for lc, inn in run(v):
            m = getattr(lc, mask_attr)
            for ch, w in rf.channels.items():
                if ch in inn.nu and ch in lc.innovations.nu:
                    mm = m & settled(lc) & np.isfinite(inn.nu[ch]) & np.isfinite(lc.innovations.nu[ch])
                    if not mm.any():
                        continue
                    s = np.sqrt(np.mean(lc.innovations.nu[ch][mm] ** 2)) or 1.0
                    tot += w * float(np.mean(inn.nu[ch][mm] ** 2)) / s ** 2
        return tot

    res = golden_section(weighted, rf.lo, rf.hi, tol=0.001 * (rf.hi - rf.lo), passes=passes)
    parts = []
    # held-out errors of each channel in units of its nominal training RMS (the objective's weighting),
    # so that channels in mm, rad/s and m/s^2 pool without the one in the largest unit deciding
    for lc, inn in run(res.x):
        for ch, w in rf.channels.items():
            if ch in inn.nu and ch in lc.innovations.nu:
                tr = lc.train & settled(lc) & np.isfinite(lc.innovations.nu[ch])
                sc = float(np.sqrt(np.mean(lc.innovations.nu[ch][tr] ** 2))) if tr.any() else 1.0
                k = np.sqrt(w) / (sc or 1.0)
                m = lc.held & settled(lc) & np.isfinite(inn.nu[ch]) & np.isfinite(lc.innovations.nu[ch])
                parts.append((k * lc.innovations.nu[ch][m], k * inn.nu[ch][m], lc.block[m]))
    from observer.discovery.causes import _pool
    eb, ea, blk = _pool(parts)
    return Candidate(rf.cause, rf.out(res.x), f"{rf.key} refitted by golden section on [{rf.lo:g}, {rf.hi:g}] "
                     f"({res.passes} passes, {res.evaluations} model runs): {rf.nominal:g} -> {res.x:.4g}",
                     list(rf.channels), float(weighted(rf.nominal) - res.fx), rf.practical(res.x), eb, ea, blk,
                     unit="x nominal training RMS (weighted channels)")


# ----------------------------------------------------------------------------- from an estimate CSV
#: observer innovation channel (observer/estimator/innovations.py OBSERVER_CHANNELS, SI units of the
#: C rows) -> (log column, factor from the observer's unit to the log's unit). fork: q1 is extension in
#: m, fork_mm is compression from top-out in mm, so a +1 m innovation of q1 is -1000 mm of fork_mm.
#: swingarm (q2, rad) maps to rear_stroke_mm only through the stroke geometry (6.6.8): kept in rad.
OBSERVER_TO_LOG: dict[str, tuple[str, float]] = {
    "wx": ("wx_radps", 1.0), "wy": ("wy_radps", 1.0), "wz": ("wz_radps", 1.0),
    "wheel_front": ("wheel_front_radps", 1.0), "wheel_rear": ("wheel_rear_radps", 1.0),
    "fork": ("fork_mm", -1000.0), "swingarm": ("swingarm_rad", 1.0), "roll": ("roll_rad", 1.0),
}


def innovations_from_estimate(log_columns: dict[str, np.ndarray], est_columns: dict[str, np.ndarray]) -> Innovations:
    """Innovations from an observer estimate table (``motobs estimate`` EST.csv columns innov_<c>,
    innov_var_<c>, nis_<c>, and the estimate columns) on the log's time base. The predicted measurement
    of a logged channel is the measured value minus its innovation."""
    t = np.asarray(log_columns["t_s"], float)
    te = np.asarray(est_columns["t_s"], float)
    same = len(te) == len(t) and np.allclose(te, t)

    def on_log(x):
        x = np.asarray(x, float)
        return x if same else np.interp(t, te, x)

    nu, pred, var = {}, {}, {}
    for c, (ch, k) in OBSERVER_TO_LOG.items():
        col = f"innov_{c}"
        if col not in est_columns:
            continue
        nu[ch] = k * on_log(est_columns[col])
        if f"innov_used_{c}" in est_columns:
            nu[ch] = np.where(on_log(est_columns[f"innov_used_{c}"]) > 0.5, nu[ch], np.nan)
        if f"innov_var_{c}" in est_columns:
            var[ch] = k * k * on_log(est_columns[f"innov_var_{c}"])
        if ch in log_columns:
            pred[ch] = np.asarray(log_columns[ch], float) - np.nan_to_num(nu[ch])
    nis_cols = [c for c in est_columns if c.startswith("nis_")]
    nis = None
    if nis_cols:   # sum over the channels that have a NIS at the step (gated or absent ones are NaN)
        stack = np.vstack([on_log(est_columns[c]) for c in nis_cols])
        nis = np.where(np.isfinite(stack).any(axis=0), np.nansum(stack, axis=0), np.nan)
    estimates = {c: on_log(v) for c, v in est_columns.items()
                 if not c.startswith(("innov", "nis_")) and c != "t_s"}
    return Innovations(t, nu, pred, var, nis, len(nis_cols), estimates)


def attach_estimate_files(ctx: Context, est_paths: list[str]) -> list[str]:
    """Use precomputed observer estimate CSVs (one per log, same order) as the innovations."""
    from observer.discovery.logdata import check_not_truth, _read_csv_numpy
    if len(est_paths) != len(ctx.logs):
        raise ValueError(f"--estimates: {len(est_paths)} files for {len(ctx.logs)} logs")
    for lc, p in zip(ctx.logs, est_paths):
        est = _read_csv_numpy(check_not_truth(p), max_gap_periods=1e9)
        lc.innovations = innovations_from_estimate(lc.log.columns, est.columns)
    return [f"innovations from estimate files: {', '.join(est_paths)}"]
