"""Log-only longitudinal force balance of the bike (4.5.5, 4.7, 6.6.3, 6.6.10, Table 6.1).

What it is for: the aerodynamic drag area, a wind, an added mass and the road grade all act along the
direction of travel, and the observer of issue 7 cannot re-fit them on lap data (its aero uses road
speed, its mass matrix is fixed, it has no road pitch). From the measured log and the nominal bike
file alone the longitudinal balance of bike and rider is

    m_eff a = F_drive - F_brake - F_aero - F_r(v) - F_wi(v) - m g sin(grade)

with (SI, x forward along the bike's heading, a = dv/dt > 0 accelerating; ISO 8855 as the log)

    F_drive = eta N_g T_e(rpm, throttle) / R_r            clutch engaged (rpm = N_g omega_r), eta on T_e > 0
              - I_c N_g^2 domega_r/dt / R_r               crank inertia reflected to the wheel (4.5.3)
    F_brake = k_f p_f / R_f + k_r p_r / R_r               torque = constant x pressure (6.6.10)
    R_f, R_r = R0 - Fz / C_z                              the loaded radius is Fx's lever arm (torque_arms_m)
    F_aero  = 1/2 rho CdA v_air |v_air|                   eq. 4.5, v_air = v + w cos(psi - psi_w)
    F_r     = c1 v + c0                                   eq. 4.7 (mechanical drag)
    F_wi    = -(I_f/R_f^2 + I_r/R_r^2) a_cd(v)            the wheel-inertia share of the coast-down drag
                                                          (observer/forces/aero.py, 4.5.5)
    m_eff a = m a + I_f domega_f/dt / R_f + I_r domega_r/dt / R_r

T_e is the engine map of 4.7 (wide-open curve, closed-throttle line, part-throttle fraction, fuel cut at
the limiter), N_g = primary x gear x final (Table 6.1). The residual

    r = a - (F_drive - F_brake - F_aero - F_r - F_wi - I a_w terms) / m        (m/s^2)

is zero on a flat road for the nominal bike. An extension adds a term linear in one parameter:

    CdA scale s:       r = -(s - 1) (1/2 rho CdA v^2) / m
    wind w along psi0: r = -(1/2 rho CdA ((v + u)^2 - v^2)) / m,  u = w_x cos(psi - psi0) + w_y sin(psi - psi0)
    added mass dm:     r = -dm a / m          (the drive and brake forces are known, so a extra mass
                                                shows as a smaller acceleration per newton)
    road grade:        a_x,measured - dv/dt = g sin(grade(s)) (+ body pitch from the suspension)

Samples used: speed above a minimum, nearly upright (|v x GPS course rate| small, so the rolling radius
and the tyre drag are the straight-running ones), brakes off and throttle steady with margins (the
engine map is quasi-static; the 1 Hz low-pass of the residual must not smear a braking transient into
the drive samples), clutch engaged or throttle closed, away from gear changes (the road grade's a_x -
dv/dt needs only upright: Balance.upright). All of it is from the log: speed from the pulse-compensated
front wheel on its leaned radius, anchored to the GPS Doppler speed below 1 Hz (road_speed), heading
from the GPS course, gear and rpm from the logger.

Training / held-out: whole laps. A log whose last lap is not closed (the usual 2-lap log ends just
before the line) has only one complete lap, so the discovery context cuts it into time pieces; the
pieces then cover the same track sections in every lap (training: the straights, held out: the
corners). Here the laps from the GPS line crossing are used instead whenever there are at least two
laps of at least ``min_lap_fraction`` of the lap time: even laps train, odd laps are held out.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from observer.config import ConfigNode, config_path, load_yaml
from observer.discovery.context import LogContext
from observer.discovery.laps import detect_laps, gps_fix_indices, latlon_to_local_m
from observer.discovery.logdata import LogError
from observer.discovery.settings import Settings
from observer.discovery.signals import derivative, gps_course_rate, lowpass, min_duration, pulse_compensated_speed


@dataclass(frozen=True)
class LongitudinalSettings:
    """The ``longitudinal`` block of configs/discovery/diagnose.yaml (defaults = the shipped values)."""

    bike: str = "cbr600rr.yaml"            # configs/bikes file of the nominal bike
    min_speed_mps: float = 10.0
    max_lateral_accel_mps2: float = 3.5
    brake_on_bar: float = 1.0
    brake_margin_s: float = 0.5
    include_braking: float = 0.0           # 1: steady braking samples count too (pressure not changing fast)
    brake_rate_bar_per_s: float = 40.0      # of the 2 Hz low-passed pressures
    throttle_rate_per_s: float = 1.0        # of the 2 Hz low-passed throttle (0..1 per s)
    throttle_margin_s: float = 0.3
    throttle_closed: float = 0.02
    shift_margin_s: float = 0.3
    engaged_rpm_tolerance: float = 0.05
    residual_lowpass_hz: float = 1.0
    min_piece_s: float = 0.5
    min_lap_fraction: float = 0.8
    min_glr: float = 9.0
    min_fit_percent: float = 65.0
    max_residual_rms_mps2: float = 1.0
    mass_min_accel_mps2: float = 1.0
    mass_min_drive_s: float = 2.0
    practical_cda_scale: float = 0.15
    practical_headwind_mps: float = 2.0
    practical_mass_kg: float = 5.0
    practical_grade_scale: float = 0.25
    max_cross_track_m: float = 25.0
    lean_radius: float = 1.0               # 1: the front wheel rolls on its leaned profile radius (road_speed)
    gps_fuse_hz: float = 1.0               # GPS Doppler speed below this, the wheel above (0: wheel only)
    gps_lowpass_hz: float = 2.0            # of the 10 Hz latency-compensated Doppler speed first
    roll_lowpass_hz: float = 1.5           # of the IMU channels of the log-only roll reference

    @classmethod
    def from_settings(cls, settings: Settings) -> "LongitudinalSettings":
        try:
            root = load_yaml(settings.source)
        except Exception:
            return cls()
        if "longitudinal" not in root:
            return cls()
        node = root.child("longitudinal")
        vals = {}
        for f in fields(cls):
            if f.name in node:
                vals[f.name] = node.string(f.name) if f.name == "bike" else node.number(f.name)
        return cls(**vals)


@dataclass(frozen=True)
class LongitudinalModel:
    """The nominal bike's longitudinal parameters, from its configs/bikes file (via observer.forces)."""

    mass_kg: float
    gravity_mps2: float
    radius_front_m: float
    radius_rear_m: float
    inertia_front_kgm2: float
    inertia_rear_kgm2: float
    crank_inertia_kgm2: float
    ratios: np.ndarray                 # [0, N_1 .. N_6], crank : rear wheel
    efficiency: float
    brake_front_nm_per_bar: float
    brake_rear_nm_per_bar: float
    rho_kgpm3: float
    cda_m2: float
    mech_lin_nspm: float
    mech_const_n: float
    coast_pqr: tuple[float, float, float]
    wheel_inertia_drag: bool
    engine: object                     # observer.forces.engine.EngineParams
    unloaded_radius_m: tuple[float, float]      # (front, rear) UNLOADED_RADIUS of the bike's .tir files
    vertical_stiffness_npm: tuple[float, float]  # (front, rear) VERTICAL_STIFFNESS
    com_height_m: float                # combined CoM above the wheelbase line (thesis_observer.combined_com)
    com_fraction: float                # combined CoM along the wheelbase from the rear contact (static front share)
    wheelbase_m: float
    profile_front: np.ndarray          # observer.tyre.profile TyreProfile.to_vector() of the front tyre

    @classmethod
    def from_bike(cls, path: str | Path) -> "LongitudinalModel":
        from observer.estimator.thesis_observer import combined_com
        from observer.forces.assemble import BikeForces
        from observer.model.params import load_bike
        from observer.tyre.params import load_tir
        from observer.tyre.profile import TyreProfile
        b = BikeForces.from_file(path)
        a = b.aero
        root = load_yaml(path)
        com_x, com_z, _, _ = combined_com(root)
        wheelbase = float(root.child("geometry").array("front_axle", ndim=1)[0])
        bk = load_bike(path)
        tf, tr = load_tir(bk.front.tir), load_tir(bk.rear.tir)
        return cls(b.total_mass_kg, b.gravity_mps2, b.rolling_radius_front_m, b.rolling_radius_rear_m,
                   a.spin_inertia_front_kgm2, a.spin_inertia_rear_kgm2, b.crank.reflected_inertia_kgm2(1.0),
                   b.gearbox.overall_ratios(), b.gearbox.efficiency, b.brakes.front_nm_per_bar,
                   b.brakes.rear_nm_per_bar, a.rho_kgpm3, a.cda_m2, a.mech_drag_lin_nspm, a.mech_drag_const_n,
                   (a.coast_p_per_m, a.coast_q_per_s, a.coast_r_mps2), a.wheel_inertia_drag, b.engine,
                   (float(tf.get("UNLOADED_RADIUS")), float(tr.get("UNLOADED_RADIUS"))),
                   (float(tf.get("VERTICAL_STIFFNESS")), float(tr.get("VERTICAL_STIFFNESS"))),
                   float(com_z), float(com_x / wheelbase), wheelbase, TyreProfile.from_tir(bk.front.tir).to_vector())

    def torque_arms_m(self, a_mps2: np.ndarray, f_aero_n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(front, rear) lever arm of Fx in each wheel's torque balance, m: the loaded radius R0 - Fz / C_z
        (upright, 5.5), with Fz from the static share and the pitch balance of the longitudinal forces
        (m a + F_aero) h / L. Against the effective rolling radius R_e the rear arm is ~2.4 % shorter under
        drive (Fz_r ~ 2100 N), so the same engine torque pushes 2.4 % harder (clean simulated laps: without
        it the balance reads -5.6 kg and a ~+0.1 m/s^2 residual under drive)."""
        m, g = self.mass_kg, self.gravity_mps2
        fz_r = m * g * (1.0 - self.com_fraction) + (m * a_mps2 + f_aero_n) * self.com_height_m / self.wheelbase_m
        fz_f = m * g - fz_r
        (r0f, r0r), (czf, czr) = self.unloaded_radius_m, self.vertical_stiffness_npm
        return r0f - np.clip(fz_f, 0.0, None) / czf, r0r - np.clip(fz_r, 0.0, None) / czr

    def engine_torque_nm(self, rpm: np.ndarray, throttle: np.ndarray) -> np.ndarray:
        """Vectorised 4.7 map (observer.forces.engine.engine_torque_nm)."""
        e = self.engine
        rpm = np.asarray(rpm, float)
        c0, c1 = e.closed_torque_nm
        r0, r1 = e.closed_rpm
        t_closed = c0 + (rpm - r0) * (c1 - c0) / (r1 - r0)
        f = np.interp(np.clip(throttle, 0.0, 1.0), e.throttle, e.torque_fraction)
        t = t_closed + f * (np.interp(rpm, e.wot_rpm, e.wot_torque_nm) - t_closed)
        return np.where(rpm >= e.limiter_rpm, t_closed, t)

    def half_rho_cda_over_m(self) -> float:
        return 0.5 * self.rho_kgpm3 * self.cda_m2 / self.mass_kg


_MODELS: dict[str, LongitudinalModel] = {}


def model_for(cfg: LongitudinalSettings) -> LongitudinalModel:
    if cfg.bike not in _MODELS:
        _MODELS[cfg.bike] = LongitudinalModel.from_bike(config_path("bikes", cfg.bike))
    return _MODELS[cfg.bike]


@dataclass
class Balance:
    """Per-sample signals of one log (all arrays of the log's length)."""

    v: np.ndarray           # road speed, m/s (pulse-compensated front wheel)
    a: np.ndarray           # dv/dt, m/s^2
    r: np.ndarray           # balance residual, m/s^2 (low-passed)
    ok: np.ndarray          # samples the balance is valid on (module docstring)
    psi: np.ndarray         # GPS course, rad (ENU, CCW from east), unwrapped
    psi0: float             # course on the start/finish line (laps) or at the start of the log
    train: np.ndarray
    held: np.ndarray
    block: np.ndarray
    unit: str
    m: float
    upright: np.ndarray     # samples for a_x - dv/dt (road grade): upright, above the speed, any drive state


def _dilate(mask: np.ndarray, half_s: float, fs: float) -> np.ndarray:
    k = int(round(half_s * fs))
    if k <= 0:
        return mask
    return np.convolve(mask.astype(float), np.ones(2 * k + 1), mode="same") > 0


def gps_course(log, latency_s: float) -> np.ndarray | None:
    """GPS course (rad, ENU, CCW from east, unwrapped) on the log's time base: the chord between fixes
    k-2 and k+2, placed at the fix time minus the GPS latency."""
    if not log.has("gps_lat_deg", "gps_lon_deg"):
        return None
    idx = gps_fix_indices(log["gps_lat_deg"], log["gps_lon_deg"])
    if len(idx) < 10:
        return None
    e, n = latlon_to_local_m(log["gps_lat_deg"][idx], log["gps_lon_deg"][idx], log["gps_lat_deg"][idx[0]],
                             log["gps_lon_deg"][idx[0]])
    h = 2
    de, dn = e[2 * h:] - e[:-2 * h], n[2 * h:] - n[:-2 * h]
    moving = np.hypot(de, dn) > 2.0
    if moving.sum() < 5:
        return None
    course = np.unwrap(np.arctan2(dn, de)[moving])
    tc = log.t_s[idx][h:-h][moving] - latency_s
    return np.interp(log.t_s, tc, course)


def road_speed(lg, settings: Settings, md: LongitudinalModel, cfg: LongitudinalSettings) -> np.ndarray:
    """Road speed v (m/s) from the log: the pulse-compensated front wheel (free rolling under drive) on
    its leaned rolling radius, anchored below ``gps_fuse_hz`` to the GPS Doppler speed.

    Leaned radius: the contact moves onto the profile's shoulder with camber, z(gamma) < z(0) (5.5,
    observer.tyre.profile), so v = omega (R_e + z(phi) - z(0)); phi is the log-only steady-turn roll
    atan(-v psi'/g) + atan(a_y/a_z) (causes_lateral's reference; fixed-point passes). Without it v reads
    up to ~4.5 % high in corners and dv/dt ~0.3 m/s^2 low on every corner exit (clean simulated laps).
    GPS: the Doppler speed of the antenna (no slip, no radius), fixes moved back by the GPS latency
    (6.6.12); the complementary split v = v_w + LP(v_gps - v_w) keeps the wheel's resolution and the
    GPS's accuracy (clean simulated laps: dv/dt error on the balance samples 0.15 -> 0.10 m/s^2 rms).
    """
    fs = lg.fs_hz
    v = lowpass(pulse_compensated_speed(lg, settings, "front"), 3.0, fs)
    if cfg.lean_radius and lg.has("ay_mps2", "az_mps2", "wy_radps", "wz_radps"):
        from observer.discovery.causes_lateral import _profile_yz
        lp = lambda x: lowpass(np.asarray(x, float), cfg.roll_lowpass_hz, fs)
        ay, az, wy, wz = lp(lg["ay_mps2"]), lp(lg["az_mps2"]), lp(lg["wy_radps"]), lp(lg["wz_radps"])
        w = v / settings.nominal.wheel_radius_front_m
        pf, re = md.profile_front, settings.nominal.wheel_radius_front_m
        roll = np.zeros(lg.n)
        for _ in range(4):
            vl = w * (re + _profile_yz(pf, roll)[1] - pf[10])
            yaw = np.sin(roll) * wy + np.cos(roll) * wz
            roll = np.arctan(-vl * yaw / md.gravity_mps2) + np.arctan2(ay, np.maximum(az, 1e-3))
        v = w * (re + _profile_yz(pf, roll)[1] - pf[10])
    if cfg.gps_fuse_hz > 0 and "gps_speed_mps" in lg.columns:
        gs = lg["gps_speed_mps"]
        idx = np.flatnonzero(np.r_[True, np.diff(gs) != 0])
        if len(idx) >= 20:
            vg = np.interp(lg.t_s, lg.t_s[idx] - settings.nominal.gps_latency_s, gs[idx])
            v = v + lowpass(lowpass(vg, cfg.gps_lowpass_hz, fs) - v, cfg.gps_fuse_hz, fs)
    return v


def lap_split(lc: LogContext, settings: Settings, cfg: LongitudinalSettings):
    """(train, held, block, unit, lap_start_indices) by whole laps (module docstring)."""
    if "long_split" in lc.cache:
        return lc.cache["long_split"]
    out = (lc.train, lc.held, lc.block, lc.unit, [lp.i_start for lp in lc.laps] if lc.unit == "laps" else [])
    if lc.unit != "laps":
        try:
            laps = detect_laps(lc.log, wheel_radius_m=settings.nominal.wheel_radius_rear_m)
        except LogError:
            laps = []
        full = [lp for lp in laps if lp.complete]
        if full and len(laps) >= 2:
            t_lap = float(np.median([lp.t_end_s - lp.t_start_s for lp in full]))
            use = [lp for lp in laps if lp.t_end_s - lp.t_start_s >= cfg.min_lap_fraction * t_lap]
            if len(use) >= 2:
                n = lc.log.n
                lid = np.full(n, -1)
                for j, lp in enumerate(use):
                    lid[lp.i_start:lp.i_end] = j
                train = (lid >= 0) & (lid % 2 == 0)
                held = (lid >= 0) & (lid % 2 == 1)
                block = np.where(held, 1000 * lc.index + lid, -1)
                out = (train, held, block, "laps", [lp.i_start for lp in use])
    lc.cache["long_split"] = out
    return out


def balance(lc: LogContext, settings: Settings, cfg: LongitudinalSettings) -> Balance | None:
    """The balance residual and its sample mask for one log (cached); None without the channels."""
    if "long_balance" in lc.cache:
        return lc.cache["long_balance"]
    lg = lc.log
    need = ("wheel_front_radps", "wheel_rear_radps", "rpm", "throttle_pct", "gear", "brake_front_bar",
            "brake_rear_bar")
    if not lg.has(*need):
        lc.cache["long_balance"] = None
        return None
    md = model_for(cfg)
    fs = lg.fs_hz
    nom = settings.nominal
    v_f = lowpass(pulse_compensated_speed(lg, settings, "front"), 3.0, fs)
    v_r = lowpass(pulse_compensated_speed(lg, settings, "rear"), 3.0, fs)
    w_f, w_r = v_f / nom.wheel_radius_front_m, v_r / nom.wheel_radius_rear_m
    v = road_speed(lg, settings, md, cfg)
    a = derivative(v, fs, 0.25)
    aw_f, aw_r = derivative(w_f, fs, 0.25), derivative(w_r, fs, 0.25)
    gear = np.clip(np.round(lg["gear"]).astype(int), 0, len(md.ratios) - 1)
    n_g = md.ratios[gear]
    rpm, thr = lg["rpm"], lg["throttle_pct"] / 100.0
    engaged = (n_g > 0) & (np.abs(rpm - n_g * w_r * 60.0 / (2 * np.pi)) < cfg.engaged_rpm_tolerance * np.maximum(rpm, 1.0))
    te = md.engine_torque_nm(rpm, thr)
    eta = np.where(te > 0, md.efficiency, 1.0)
    f_aero = 0.5 * md.rho_kgpm3 * md.cda_m2 * v * np.abs(v)
    rf, rr = md.torque_arms_m(lowpass(a, cfg.residual_lowpass_hz, fs), f_aero)
    f_drive = np.where(engaged, eta * n_g * te / rr - md.crank_inertia_kgm2 * n_g ** 2 * aw_r / rr, 0.0)
    f_brake = md.brake_front_nm_per_bar * lg["brake_front_bar"] / rf + md.brake_rear_nm_per_bar * lg["brake_rear_bar"] / rr
    f_wheels = md.inertia_front_kgm2 * aw_f / rf + md.inertia_rear_kgm2 * aw_r / rr
    f_mech = md.mech_lin_nspm * v + md.mech_const_n
    p, q, r0 = md.coast_pqr
    f_wi = -(md.inertia_front_kgm2 / md.radius_front_m ** 2 + md.inertia_rear_kgm2 / md.radius_rear_m ** 2) \
        * (p * v * v + q * v + r0) \
        if md.wheel_inertia_drag else 0.0
    res = a - (f_drive - f_brake - f_wheels - f_aero - f_mech - f_wi) / md.mass_kg
    res = lowpass(res, cfg.residual_lowpass_hz, fs)

    psi = gps_course(lg, nom.gps_latency_s)
    cr = gps_course_rate(lg)
    upright = np.abs(v * cr) < cfg.max_lateral_accel_mps2 if cr is not None else \
        np.abs(v * lowpass(lg["wz_radps"], 1.0, fs)) < cfg.max_lateral_accel_mps2
    if cfg.include_braking:
        p_rate = sum(np.abs(derivative(lowpass(lg[ch], 2.0, fs), fs, 0.25)) for ch in ("brake_front_bar", "brake_rear_bar"))
        brakes = _dilate(p_rate > cfg.brake_rate_bar_per_s, cfg.brake_margin_s, fs)
    else:
        brakes = _dilate((lg["brake_front_bar"] >= cfg.brake_on_bar) | (lg["brake_rear_bar"] >= cfg.brake_on_bar),
                         cfg.brake_margin_s, fs)
    thr_moving = _dilate(np.abs(derivative(lowpass(thr, 2.0, fs), fs, 0.25)) > cfg.throttle_rate_per_s,
                         cfg.throttle_margin_s, fs)
    shifts = _dilate(np.abs(np.diff(np.r_[gear[0], gear])) > 0, cfg.shift_margin_s, fs)
    drive_state = engaged | (thr < cfg.throttle_closed)     # not a slipping clutch
    train, held, block, unit, starts = lap_split(lc, settings, cfg)
    ok = (v > cfg.min_speed_mps) & upright & ~brakes & ~thr_moving & ~shifts & drive_state & (train | held)
    ok = min_duration(ok, int(cfg.min_piece_s * fs))
    # is the nominal balance a model of this log at all? (a log whose drive channels do not follow the
    # bike file's engine and gearing, e.g. a synthetic one, has no balance to extend)
    tr_ok = ok & train
    a_lp = lowpass(a, cfg.residual_lowpass_hz, fs)
    # 100 (1 - ||r|| / ||sum |F_i| / m||): the residual against the size of the forces the balance adds
    # up (not fit % of a: steady riding has a ~ 0 while the drive and the drag are large)
    f_size = lowpass((np.abs(f_drive) + np.abs(f_brake) + f_aero + f_mech) / md.mass_kg, cfg.residual_lowpass_hz, fs)
    fit = 100.0 * (1.0 - np.linalg.norm(res[tr_ok]) / max(np.linalg.norm(f_size[tr_ok]), 1e-9)) \
        if tr_ok.sum() > 10 else float("nan")
    rms = float(np.sqrt(np.mean(res[tr_ok] ** 2))) if tr_ok.sum() > 10 else float("nan")
    if not np.isfinite(fit) or fit < cfg.min_fit_percent or not rms <= cfg.max_residual_rms_mps2:
        lc.cache["long_balance"] = None
        lc.cache["long_balance_fit_percent"] = fit
        return None
    if psi is None:
        psi, psi0 = np.full(lg.n, np.nan), float("nan")
    else:
        at = [i for i in starts if 0 <= i < lg.n]
        psi0 = float(np.angle(np.mean(np.exp(1j * psi[at])))) if at else float(psi[0])
    # a_x - dv/dt needs neither the engine map nor the brakes: every upright sample in a lap (braking
    # included: the GPS-anchored speed has no tyre slip below 1 Hz, the strokes carry the pitch)
    up = min_duration((v > cfg.min_speed_mps) & upright & (train | held), int(cfg.min_piece_s * fs))
    out = Balance(v, a, res, ok, psi, psi0, train, held, block, unit, md.mass_kg, up)
    lc.cache["long_balance"] = out
    return out
