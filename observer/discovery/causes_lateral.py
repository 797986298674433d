"""Lateral plant causes from the steady-turn balance of the accelerometers: rider_lean (4.6, eq. 4.11).

Signs: ISO 8855 (x forward, y left, z up); roll phi > 0 leaning right; yaw rate psi' < 0 turning right;
a_y, a_z the IMU's specific forces in the bike frame (a_z ~ +g upright). Settings:
configs/discovery/lateral.yaml; masses, CoM, spin inertias and tyre profiles from the observer's bike file.

Physics (thesis 4.6, Fig. 4.15, with the wheels' gyroscopic couple that eq. 4.8 leaves out). In a steady
turn the tyre forces act on the wheelbase line W, so the moment about W of the "gravity minus inertia"
force -M_M f at the combined mass centre (f = (a_y, a_z) what the accelerometer reads; lateral offset Y
from the centre plane, height Z above W) equals the rate of change of the spin angular momentum: the
wheels and crank spin about the bike's y axis (0, cos phi, sin phi) with H = I_f w_f + I_r w_r + I_c w_c
(forward rolling spins about +y) and precess at psi' about z, dH/dt = psi' z x H, whose x part is
-H psi' cos phi. So

    M_M (Z a_y - (Y - T_y) a_z) = -H psi' cos phi
    Y   = T_y + Z a_y / a_z + H psi' cos phi / (M_M a_z)           (eq. 4.8 + gyroscopic couple)
    A_y = (M_M / M_A) Y                                           (eqs. 4.10-4.11)

T_y (the wheelbase line's lateral offset from the tyre profiles at the cambers, negative leaning right)
as the observer computes it (rider_com.wheelbase_line_offset_m). Without the couple, clean simulated
laps give A_y = +0.014 m per rad of roll (an apparent hang-off to the OUTSIDE): the couple is
(sum I/r) v psi' / (M_M g) ~ 3.7/270 tan(phi) of the CoM offset, exactly that size.

rider_lean (firmware_sim: main-frame A CoM at A_y = -k phi, towards the inside): k is the least-squares
slope through the origin of -A_y on phi over quasi-steady cornering samples of the training laps (speed,
roll rate, |a_x|, a_z limits of lateral.yaml). Score: GLR of that one regressor on samples thinned to
score_rate_hz (~chi2(1)). Extension: the hang-off in the balance. Gain: the low-passed a_y of held-out
steady samples against its prediction from the balance,
    a_y_hat(k) = a_z (-(M_A / M_M) k phi - T_y - H psi' cos phi / (M_M a_z)) / Z,
before (k = 0, the nominal rider on the centre plane) and after (k fitted), m/s^2.

Roll and cambers (lateral.yaml roll_source): "log", the steady-turn reference atan(-v psi'/g) + atan(a_y/a_z)
from the log alone with camber = roll (the default: the observer's roll, the same reference anchored to the
integrated roll gyro by a slow filter, carries its start-up memory into the first lap: on clean simulated
logs the training-lap slope was -0.007..-0.010 m/rad against +0.000..+0.005 on the held-out lap, while
the log reference gives the two laps within 0.002 m/rad); or "observer", its roll and camber estimates.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from observer.config import config_path, load_yaml
from observer.discovery.causes import Candidate, _finite_like, _pool
from observer.discovery.context import Context, LogContext
from observer.discovery.residuals import bin_by
from observer.discovery.signals import lowpass, wheel_speed_mps

SETTINGS_FILE = ("discovery", "lateral.yaml")


@dataclass(frozen=True)
class LateralBike:
    """What the balance needs from the bike file (the observer's parameter set)."""

    total_mass_kg: float          # M_M, bike + rider
    body_a_mass_kg: float         # M_A, main frame + rider
    com_height_m: float           # Z, combined CoM above the wheelbase line (reference pose)
    com_fraction: float           # combined CoM position along the wheelbase from the rear contact (0..1)
    spin_inertia_front_kgm2: float
    spin_inertia_rear_kgm2: float
    crank_inertia_kgm2: float     # signed: + when the crank spins with the wheels
    profile_front: np.ndarray     # observer.tyre.profile TyreProfile.to_vector()
    profile_rear: np.ndarray
    gravity_mps2: float


@dataclass(frozen=True)
class RiderLeanSettings:
    lowpass_hz: float
    min_speed_mps: float
    max_roll_rate_radps: float
    max_abs_ax_mps2: float
    min_az_mps2: float
    min_abs_roll_rad: float
    min_cornering_s: float
    score_rate_hz: float
    min_glr: float
    practical_m_per_rad: float
    roll_bins: int
    roll_source: str              # "log" (steady-turn reference from the log) or "observer" (its roll estimate)


@dataclass(frozen=True)
class GripSettings:
    channels: tuple[tuple[str, float], ...]   # (log channel, weight) of the refit's error
    lo: float                                   # lowest scale searched (the search is lo..1: a grip loss)
    tol: float
    passes: int
    practical: float                            # |scale - 1| worth reporting
    min_abs_roll_rad: float                     # samples used: cornering, |observer roll| above this
    min_heldout_gain: float                     # relative held-out RMS drop needed to call the size practical


@lru_cache(maxsize=4)
def load_lateral(path: str | None = None) -> tuple[LateralBike, RiderLeanSettings]:
    """(bike, rider_lean settings) from configs/discovery/lateral.yaml and the bike file it points to."""
    from observer.estimator.thesis_observer import combined_com
    from observer.model.params import load_bike
    from observer.tyre.profile import TyreProfile
    p = Path(path) if path else config_path(*SETTINGS_FILE)
    root = load_yaml(p)
    obs = load_yaml(config_path(root.string("bike_from")))
    bike_file = config_path(*Path(obs.child("thesis_observer").string("bike")).parts)
    broot = load_yaml(bike_file)
    com_x, com_z, m_tot, m_a = combined_com(broot)
    wheelbase = broot.child("geometry").array("front_axle", ndim=1)[0]
    bodies = broot.child("bodies")
    spin = {}
    for name in bodies.keys():
        for w in ("front", "rear"):
            if name.startswith(f"{w}_wheel"):
                spin[w] = bodies.child(name).number("spin_inertia_kgm2", gt=0)
    if set(spin) != {"front", "rear"}:
        raise bodies.error("front_wheel_*/rear_wheel_*", "both wheels with spin_inertia_kgm2")
    eng = broot.child("engine")
    i_c = eng.number("crank_inertia_kgm2", ge=0) * (1.0 if eng.boolean("crank_spins_forward") else -1.0)
    bk = load_bike(bike_file)
    bike = LateralBike(m_tot, m_a, com_z, com_x / wheelbase, spin["front"], spin["rear"], i_c,
                       TyreProfile.from_tir(bk.front.tir).to_vector(), TyreProfile.from_tir(bk.rear.tir).to_vector(),
                       bk.gravity_mps2)
    r = root.child("rider_lean")
    st = RiderLeanSettings(r.number("lowpass_hz", gt=0), r.number("min_speed_mps", ge=0),
                           r.number("max_roll_rate_radps", gt=0), r.number("max_abs_ax_mps2", gt=0),
                           r.number("min_az_mps2", gt=0), r.number("min_abs_roll_rad", ge=0),
                           r.number("min_cornering_s", gt=0), r.number("score_rate_hz", gt=0), r.number("min_glr", ge=0),
                           r.number("practical_m_per_rad", ge=0), r.integer("roll_bins", ge=2),
                           r.string("roll_source", choices=("log", "observer")))
    return bike, st


def load_grip_settings(path: str | None = None) -> GripSettings:
    """The tyre_lateral_grip block of configs/discovery/lateral.yaml."""
    p = Path(path) if path else config_path(*SETTINGS_FILE)
    g = load_yaml(p).child("tyre_lateral_grip")
    ch = g.child("channels")
    chans = tuple((k, ch.number(k, gt=0)) for k in ch.keys())
    if not chans:
        raise ch.error("channels", "at least one channel: weight")
    return GripSettings(chans, g.number("lo", gt=0, lt=1), g.number("tol", gt=0), g.integer("passes", ge=1),
                        g.number("practical", gt=0), g.number("min_abs_roll_rad", ge=0),
                        g.number("min_heldout_gain", ge=0, lt=1))


def _profile_yz(coeffs: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Contact position (y, z) of observer.tyre.profile at camber gamma (vectorised profile_contact()[:2]):
    y lateral in the wheel frame, z the centre-to-contact distance in the wheel plane."""
    b1, b2, b3 = coeffs[4], coeffs[5], coeffs[6]
    c1, c2, c3, c4 = coeffs[7], coeffs[8], coeffs[9], coeffs[10]
    g2 = gamma * gamma
    return ((b1 * g2 + b2) * g2 + b3) * gamma, ((c1 * g2 + c2) * g2 + c3) * g2 + c4


@dataclass
class Balance:
    """Per-sample quantities of the steady-turn balance (module docstring), low-passed."""

    roll: np.ndarray
    ay: np.ndarray
    az: np.ndarray
    t_y: np.ndarray           # wheelbase-line offset from the tyre profiles, m
    z_m: np.ndarray           # Z: combined CoM height above the wheelbase line at the cambers, m
    gyro_y: np.ndarray        # H psi' cos(phi) / (M_M a_z), m
    steady: np.ndarray        # quasi-steady cornering samples (bool)

    def body_a_offset_m(self, bike: LateralBike) -> np.ndarray:
        """A_y of eq. 4.11 with the gyroscopic couple (module docstring)."""
        y = self.t_y + self.z_m * self.ay / self.az + self.gyro_y
        return bike.total_mass_kg / bike.body_a_mass_kg * y

    def ay_predicted(self, bike: LateralBike, k_m_per_rad: float) -> np.ndarray:
        a_off = -k_m_per_rad * self.roll
        y = bike.body_a_mass_kg / bike.total_mass_kg * a_off
        return self.az * (y - self.t_y - self.gyro_y) / self.z_m


def _roll_and_cambers(lc: LogContext, ctx: Context, lp, source: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(roll, camber front, camber rear, valid): with source "observer" (and innovations attached) its roll and
    camber estimates, else the log-only steady-turn reference atan(-v psi'/g) + atan(a_y/a_z) (fixed-point
    passes for psi' = sin(phi) w_y + cos(phi) w_z) with camber = roll."""
    lg = lc.log
    inn = lc.innovations
    est = getattr(inn, "estimates", {}) if inn is not None else {}
    if source == "observer" and "roll_rad" in est and np.isfinite(est["roll_rad"]).any():
        from observer.discovery.innovations import settled
        roll = est["roll_rad"]
        ok = np.isfinite(roll) & settled(lc)
        roll = lp(np.where(ok, roll, 0.0))
        gf = lp(np.nan_to_num(est.get("camber_front_rad", roll)))
        gr = lp(np.nan_to_num(est.get("camber_rear_rad", roll)))
        return roll, gf, gr, ok
    g = ctx.settings.nominal.gravity_mps2
    bike = load_lateral()[0]
    w_f = lp(lg["wheel_front_radps"])
    ay, az = lp(lg["ay_mps2"]), lp(lg["az_mps2"])
    wy, wz = lp(lg["wy_radps"]), lp(lg["wz_radps"])
    roll = np.zeros(lg.n)
    for _ in range(4):
        # the leaned tyre rolls on the smaller radius of its contact on the profile (z(gamma) < z(0): 5.6 %
        # less at 0.8 rad on the front D211), as the observer's rolling radius; without it the road speed,
        # and so the roll reference, read ~8 % high in corners
        v = w_f * (ctx.settings.nominal.wheel_radius_front_m + _profile_yz(bike.profile_front, roll)[1]
                   - bike.profile_front[10])
        yr = np.sin(roll) * wy + np.cos(roll) * wz
        roll = np.arctan(-v * yr / g) + np.arctan2(ay, np.maximum(az, 1e-3))
    return roll, roll, roll, np.ones(lg.n, bool)


def steady_turn_balance(lc: LogContext, ctx: Context, bike: LateralBike, st: RiderLeanSettings) -> Balance | None:
    lg = lc.log
    need = ("ay_mps2", "az_mps2", "wy_radps", "wz_radps", "wheel_front_radps", "wheel_rear_radps")
    if not lg.has(*need):
        return None
    key = ("lateral_balance", st)
    if key in lc.cache:
        return lc.cache[key]
    fs = lc.fs_hz

    def lp(x):
        return lowpass(np.nan_to_num(np.asarray(x, float)), st.lowpass_hz, fs)

    roll, gf, gr, ok = _roll_and_cambers(lc, ctx, lp, st.roll_source)
    ay, az = lp(lg["ay_mps2"]), lp(lg["az_mps2"])
    yaw_rate = np.sin(roll) * lp(lg["wy_radps"]) + np.cos(roll) * lp(lg["wz_radps"])
    h = bike.spin_inertia_front_kgm2 * lp(lg["wheel_front_radps"]) + bike.spin_inertia_rear_kgm2 * lp(lg["wheel_rear_radps"])
    if "rpm" in lg.columns:
        h = h + bike.crank_inertia_kgm2 * lp(lg["rpm"]) * (2 * np.pi / 60)
    azs = np.where(np.abs(az) > 1e-6, az, np.nan)
    gyro_y = h * yaw_rate * np.cos(roll) / (bike.total_mass_kg * azs)
    (yf, zf), (yr, zr) = _profile_yz(bike.profile_front, gf), _profile_yz(bike.profile_rear, gr)
    t_y = yr + (yf - yr) * bike.com_fraction           # rider_com.wheelbase_line_offset_m
    # the contacts move up the profile with camber (z(gamma) < z(0)): the wheelbase line rises towards
    # the mass centre in the bike frame
    dzf, dzr = bike.profile_front[10] - zf, bike.profile_rear[10] - zr
    z_m = bike.com_height_m - (dzr + (dzf - dzr) * bike.com_fraction)
    v = lp(wheel_speed_mps(lg, ctx.settings, "front"))
    roll_rate = np.gradient(roll) * fs
    ax = lp(lg["ax_mps2"]) if "ax_mps2" in lg.columns else np.zeros(lg.n)
    steady = (ok & (v > st.min_speed_mps) & (np.abs(roll_rate) < st.max_roll_rate_radps)
              & (np.abs(ax) < st.max_abs_ax_mps2) & (az > st.min_az_mps2) & (np.abs(roll) > st.min_abs_roll_rad)
              & np.isfinite(gyro_y) & np.isfinite(roll))
    b = Balance(roll, ay, az, t_y, z_m, np.nan_to_num(gyro_y), steady)
    lc.cache[key] = b
    return b


def rider_lean_candidates(ctx: Context, settings_path: str | None = None) -> list[Candidate]:
    """The rider_lean candidate (module docstring), or [] when the signature is absent."""
    bike, st = load_lateral(settings_path)
    rows = []
    for lc in ctx.logs:
        b = steady_turn_balance(lc, ctx, bike, st)
        if b is not None:
            rows.append((lc, b, b.body_a_offset_m(bike)))
    if not rows:
        return []
    phi = np.concatenate([b.roll[lc.train & b.steady] for lc, b, _ in rows])
    a_y = np.concatenate([a[lc.train & b.steady] for lc, b, a in rows])
    if len(phi) < st.min_cornering_s * rows[0][0].fs_hz or np.sum(phi * phi) <= 0:
        return []
    k = float(-np.sum(phi * a_y) / np.sum(phi * phi))          # A_y = -k phi
    thin = max(1, int(round(rows[0][0].fs_hz / st.score_rate_hz)))
    r0, r1 = a_y[::thin], (a_y + k * phi)[::thin]
    rss0, rss1 = float(np.sum(r0 ** 2)), float(np.sum(r1 ** 2))
    glr = len(r0) * np.log(rss0 / rss1) if rss1 > 0 and rss0 > 0 else 0.0
    if glr < st.min_glr:
        return []
    bins = bin_by(a_y, phi, st.roll_bins, decimate=thin)
    parts, ys = [], []
    for lc, b, _ in rows:
        m = lc.held & b.steady
        y0, y1 = b.ay_predicted(bike, 0.0)[m], b.ay_predicted(bike, k)[m]
        parts.append((b.ay[m] - y0, b.ay[m] - y1, lc.block[m]))
        ys.append(b.ay[m])
    eb, ea, blk = _pool(parts)
    ev = (f"body-A CoM offset from the accelerometers (eq. 4.11 with the wheels' and crank's gyroscopic couple) "
          f"against roll on {len(phi) / rows[0][0].fs_hz:.0f} s of quasi-steady cornering (training {ctx.units()}): "
          f"A_y = -{k:.4f} m x roll (GLR {glr:.0f}); binned A_y vs roll {_bins_text(bins)}")
    return [Candidate("rider_lean", {"m_per_rad": k}, ev, ["ay_mps2"], float(glr),
                      abs(k) >= st.practical_m_per_rad, eb, ea, blk, group="rider_lean", unit="m/s^2",
                      y_meas=_finite_like(ys, parts),
                      plots={"roll_rad": phi[::thin], "offset_m": a_y[::thin]})]


def _bins_text(b) -> str:
    cells = ", ".join(f"{np.degrees(c):.0f} deg: {1000 * m:+.0f} mm" for c, m, n in zip(b.centres, b.mean, b.count) if n > 0)
    return f"{cells} (F = {b.f_stat:.1f}, p = {b.p_value:.2g})"



# ---------------------------------------------------------------------------------------------------------
# tyre_lateral_grip: 5.4.1's golden-section refit on the observer
# ---------------------------------------------------------------------------------------------------------
def tyre_grip_candidates(ctx: Context, settings_path: str | None = None) -> list[Candidate]:
    """The tyre_lateral_grip candidate, or [] without observer re-runs or when the refit stays near nominal.

    For each wheel, golden section (fitting.golden_section) on s in [lo, 1] of
        J(s) = sum_channels w_c mean_train(nu_c(s)^2) / mean_train(nu_c(1)^2)
    with nu_c(s) the observer's innovation (or prediction error) of channel c when that tyre's lateral force is
    scaled by s (observer_provider rerun, the simulator's definition). The wheel with the lower J is named; its
    held-out errors before/after are each channel's held-out innovations divided by its nominal held-out RMS and
    weighted by sqrt(w_c) (so the pooled RMS is the same weighted, normalised error as J). Samples: cornering
    (|observer roll| > min_abs_roll_rad). Practical: |s - 1| >= practical and the held-out RMS drops by at least
    min_heldout_gain (a wrong brake gain leaves a small grip "gain" in trail braking, lateral.yaml)."""
    from observer.discovery.fitting import golden_section
    gs = load_grip_settings(settings_path)
    lcs = [lc for lc in ctx.logs if lc.innovations is not None and lc.innovations.rerun is not None]
    if not lcs:
        return []
    chans = [(c, w) for c, w in gs.channels if all(c in lc.innovations.nu for lc in lcs)]
    if not chans:
        return []

    def ms(x, m):
        v = x[m]
        v = v[np.isfinite(v)]
        return float(np.mean(v * v)) if len(v) else np.nan

    def corner(lc):
        roll = lc.innovations.estimates.get("roll_rad")
        if roll is None or gs.min_abs_roll_rad <= 0:
            return np.ones(lc.log.n, bool)
        return np.abs(np.nan_to_num(np.asarray(roll, float))) > gs.min_abs_roll_rad

    mask = {(lc.index, a): getattr(lc, a) & corner(lc) for lc in lcs for a in ("train", "held")}
    norm = {(lc.index, c, a): ms(lc.innovations.nu[c], mask[(lc.index, a)]) for lc in lcs for c, _ in chans
            for a in ("train", "held")}
    fits = {}
    for wheel in ("front", "rear"):
        key = f"tyre_lateral_grip.{wheel}.scale"
        runs: dict[float, list] = {}

        def run(s, key=key, runs=runs):
            if s not in runs:
                runs[s] = [(lc, lc.innovations.rerun({key: s})) for lc in lcs]
            return runs[s]

        def cost(s):
            tot = 0.0
            for lc, inn in run(s):
                for c, w in chans:
                    n = norm[(lc.index, c, "train")]
                    if n > 0:
                        tot += w * ms(inn.nu[c], mask[(lc.index, "train")]) / n
            return tot

        res = golden_section(cost, gs.lo, 1.0, tol=gs.tol, passes=gs.passes)
        x, fx = _parabolic_step(res.history, float(res.x), float(res.fx), cost)
        fits[wheel] = (x, fx, run(x), res)
    j1 = sum(w for _, w in chans) * len(lcs)                 # J(1) by construction
    wheel = min(fits, key=lambda k: fits[k][1])
    s, j, best, res = fits[wheel]
    other = "rear" if wheel == "front" else "front"
    parts = []
    for lc, inn in best:
        m = mask[(lc.index, "held")]
        for c, w in chans:
            n = norm[(lc.index, c, "held")]
            if not n > 0:
                continue
            k = np.sqrt(w / n)
            parts.append((k * lc.innovations.nu[c][m], k * inn.nu[c][m], lc.block[m]))
    eb, ea, blk = _pool(parts)
    gain = 1.0 - float(np.sqrt(np.mean(ea ** 2)) / np.sqrt(np.mean(eb ** 2))) if len(eb) else 0.0
    ev = (f"5.4.1 golden-section refit on the observer: {wheel} tyre lateral force x {s:.3f} "
          f"({res.evaluations} model runs) lowers the weighted training error "
          f"({', '.join(f'{c} {w:g}' for c, w in chans)}; each normalised by its nominal RMS) {j1:.2f} -> {j:.2f}; "
          f"{other} tyre best at x {fits[other][0]:.3f} ({fits[other][1]:.2f}); held-out error -{100 * gain:.1f} %; searched as a loss (lo..1): a loss of "
          f"one tyre and a gain of the other are not separable on lap data")
    return [Candidate("tyre_lateral_grip", {"wheel": wheel, "scale": s}, ev, [c for c, _ in chans],
                      float(j1 - j), abs(s - 1.0) >= gs.practical and gain >= gs.min_heldout_gain, eb, ea, blk,
                      group="tyre_lateral_grip",
                      unit="normalised", y_meas=None)]


def _parabolic_step(history: list[tuple[float, float]], x: float, fx: float, f) -> tuple[float, float]:
    """One parabolic-interpolation step (Brent's final step) through the best point and its two evaluated
    neighbours: refines the golden section's bracket-quantised minimum; kept only where it lowers f."""
    pts = sorted(set(history))
    xs = [p[0] for p in pts]
    if x not in xs:
        return x, fx
    i = xs.index(x)
    if i == 0 or i == len(pts) - 1:
        return x, fx
    (a, fa), (b, fb), (c, fc) = pts[i - 1], pts[i], pts[i + 1]
    den = (b - a) * (fb - fc) - (b - c) * (fb - fa)
    if den == 0:
        return x, fx
    u = b - 0.5 * ((b - a) ** 2 * (fb - fc) - (b - c) ** 2 * (fb - fa)) / den
    if not a < u < c:
        return x, fx
    fu = float(f(u))
    return (float(u), fu) if fu < fx else (x, fx)
