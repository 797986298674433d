"""Wheel-speed Kalman filter that corrects road speed (thesis 4.12, Figs. 4.35-4.36).

Driven open loop by the logged inputs, the model's speed drifts: drag, rolling losses and the engine
map are never exactly right (4.12). The thesis corrects it with a Kalman filter on the wheel speeds,

    s_k = R + C_k P_k C_k^T,   K_k = A_k P_k C_k^T s_k^-1,
    x_{k+1} = A_k x_k + B_k u_k + K_k (y_k - C_k x_k),   P_{k+1} = A_k P_k A_k^T + Q - K_k C_k P_k A_k^T.

(the one-step predictor form; implemented below in the equivalent predict/update form, which is
what filterpy provides). Here the filter is the longitudinal part of that observer, with two states

    x = [v, b]     v  road speed, m/s (the reference speed the model's axle speeds are scaled from)
                   b  acceleration bias, m/s^2 (what the model's longitudinal force balance gets wrong)

    process   v_{k+1} = v_k + dt (a_model_k + b_k) + w_v,   b_{k+1} = b_k + w_b
              (continuous white noise: q_a on the acceleration, m^2/s^3; q_b on db/dt, m^2/s^5)
              Q = [[q_a dt + q_b dt^3/3, q_b dt^2/2], [q_b dt^2/2, q_b dt]]
    measure   z_i = omega_i * R_roll_i = h_i v + n_i,   h_i = g_i (1 + kappa_i),   i = front, rear
              g_i: axle speed along the wheel heading / v (model kinematics; 1 running straight)
              kappa_i: the model's slip ratio of that tyre (relative to the axle speed; 0 if unknown)
              var(n_i) = sigma_i^2 + (|v| (k_slip |kappa_i| + k_acc_i |a_model| / g))^2

The second term of var(n_i) is the slip-dependent noise: a tyre that transmits force slips, and the
model's kappa is only as good as the tyre model, so a wheel under drive or braking is trusted less
(k_acc_front acts in braking only, the front wheel carries no drive).

Pulse sensors (6.6.5-6.6.6: 6 bolts front, 4 rear): the channel reports the mean speed over the
last pulse period and holds it until the next edge. So (a) only a changed value is a new
measurement: a held (repeated) value is not used again, or the filter would count one pulse period
8-16 times; (b) a new value is late by about half a period plus half a tick, lag_i =
pi / (N_i omega_i) + dt/2 (capped at max_lag_s), and is brought forward with the estimated
acceleration: z_i = omega_i R_i + h_i (a_model + b) lag_i. pulses_per_rev 0 means a continuous
sensor (no hold, no lag). A held sample's NIS is reported as NaN (no new information).

Gating: each wheel's innovation is tested against the prior, NIS_i = y_i^2 / S_i > gate (chi-square,
1 dof) rejects that wheel for this step: a spinning or locking wheel (TC/ABS territory) does not drag
the speed. After max_reject consecutive rejections the wheel is accepted again (re-lock), so a filter
that has lost lock cannot reject the truth for ever. Accepted wheels are processed one after the
other as scalar updates (equal to the joint update because R is diagonal), Joseph form (as filterpy).

Two implementations over the same maths:
- ``FilterpyWheelSpeedKF``: filterpy.kalman.KalmanFilter (dim_x 2, dim_z 1, sequential updates).
- ``WheelSpeedKF``: scalar numba code, one @njit call per step, no allocation.
They agree to 1e-9 (tests/observer/test_wheel_speed_kf.py). The 800 Hz runtime uses the numba one:
filterpy spends its time in Python and small-array numpy overhead (predict + 2 updates,
deepcopy of z, matrix inverse through np.linalg): on its own more than the ~20 us budget of the whole
observer step. Measured (``motobs bench --only estimator``, this 2-core machine under other
engineers' load, 2026-12-12): filterpy 27-60 us/step; numba 0.6-1.6 us/step called from Python,
0.1-0.3 us/step inside a numba loop, and all of this package's cores chained (KF, slips, TC, both
ABS, steering correction, rider-CoM test) 0.36 us/step (``observer_components_step_us``): the
assembled step calls ``wheel_kf_step`` from its own @njit code. filterpy stays as the reference
implementation the numba one is tested against.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit
from scipy.stats import chi2

from observer.config import ConfigNode, config_path, load_yaml

# Layout of the packed parameter vector of the numba core.
(P_DT, P_QA, P_QB, P_SIG_F, P_SIG_R, P_KSLIP, P_KACC_F, P_KACC_R, P_GATE, P_MAXREJ, P_G,
 P_NPR_F, P_NPR_R, P_SKIP_HELD, P_MAXLAG) = range(15)
N_PARAMS = 15
# Layout of the per-step output vector (per wheel: innovation m/s, its variance (m/s)^2, NIS, used,
# new (a changed pulse-sensor value)); NIS is NaN for a held sample, the joint NIS unless both new.
(O_Y_F, O_S_F, O_NIS_F, O_USED_F, O_Y_R, O_S_R, O_NIS_R, O_USED_R, O_NIS_JOINT,
 O_NEW_F, O_NEW_R) = range(11)
N_OUT = 11


@dataclass(frozen=True)
class WheelSpeedKFParams:
    """Filter parameters (configs/observer.yaml, node ``wheel_speed_kf``)."""
    dt_s: float
    q_accel_m2ps3: float
    q_bias_m2ps5: float
    sigma_front_mps: float
    sigma_rear_mps: float
    k_slip: float
    k_accel_front: float
    k_accel_rear: float
    gate_nis: float
    max_reject_steps: int
    gravity_mps2: float
    initial_speed_sigma_mps: float
    initial_bias_sigma_mps2: float
    pulses_per_rev_front: int
    pulses_per_rev_rear: int
    skip_held_samples: bool
    max_lag_s: float

    @classmethod
    def from_config(cls, node: ConfigNode) -> "WheelSpeedKFParams":
        rate = node.number("rate_hz", gt=0)
        p_gate = node.number("gate_probability", gt=0, lt=0.5)
        pulses = node.child("pulse_sensor")
        return cls(
            dt_s=1.0 / rate,
            q_accel_m2ps3=node.number("q_accel_m2ps3", gt=0),
            q_bias_m2ps5=node.number("q_bias_m2ps5", ge=0),
            sigma_front_mps=node.number("sigma_front_mps", gt=0),
            sigma_rear_mps=node.number("sigma_rear_mps", gt=0),
            k_slip=node.number("k_slip", ge=0),
            k_accel_front=node.number("k_accel_front", ge=0),
            k_accel_rear=node.number("k_accel_rear", ge=0),
            gate_nis=float(chi2.isf(p_gate, 1)),
            max_reject_steps=node.integer("max_reject_steps", ge=1),
            gravity_mps2=node.number("gravity_mps2", gt=0),
            initial_speed_sigma_mps=node.number("initial_speed_sigma_mps", gt=0),
            initial_bias_sigma_mps2=node.number("initial_bias_sigma_mps2", gt=0),
            pulses_per_rev_front=pulses.integer("pulses_per_rev_front", ge=0),
            pulses_per_rev_rear=pulses.integer("pulses_per_rev_rear", ge=0),
            skip_held_samples=pulses.boolean("skip_held_samples"),
            max_lag_s=pulses.number("max_lag_s", gt=0),
        )

    @classmethod
    def load(cls, path: str | Path | None = None) -> "WheelSpeedKFParams":
        return cls.from_config(load_yaml(path or config_path("observer.yaml")).child("wheel_speed_kf"))

    def continuous(self) -> "WheelSpeedKFParams":
        """The same filter for a continuous wheel-speed sensor (no hold, no pulse lag)."""
        import dataclasses
        return dataclasses.replace(self, pulses_per_rev_front=0, pulses_per_rev_rear=0,
                                   skip_held_samples=False)

    def packed(self) -> np.ndarray:
        p = np.empty(N_PARAMS)
        p[P_DT], p[P_QA], p[P_QB] = self.dt_s, self.q_accel_m2ps3, self.q_bias_m2ps5
        p[P_SIG_F], p[P_SIG_R] = self.sigma_front_mps, self.sigma_rear_mps
        p[P_KSLIP], p[P_KACC_F], p[P_KACC_R] = self.k_slip, self.k_accel_front, self.k_accel_rear
        p[P_GATE], p[P_MAXREJ], p[P_G] = self.gate_nis, self.max_reject_steps, self.gravity_mps2
        p[P_NPR_F], p[P_NPR_R] = self.pulses_per_rev_front, self.pulses_per_rev_rear
        p[P_SKIP_HELD], p[P_MAXLAG] = float(self.skip_held_samples), self.max_lag_s
        return p

    def initial_covariance(self) -> np.ndarray:
        return np.diag([self.initial_speed_sigma_mps ** 2, self.initial_bias_sigma_mps2 ** 2])


# ----------------------------------------------------------------------------- shared scalar maths
@njit(cache=True)
def measurement_variance(speed_mps: float, kappa: float, accel_mps2: float, sigma_mps: float,
                         k_slip: float, k_accel: float, gravity_mps2: float) -> float:
    """var(n_i) = sigma^2 + (|v| (k_slip |kappa| + k_accel |a| / g))^2, (m/s)^2."""
    slip_part = abs(speed_mps) * (k_slip * abs(kappa) + k_accel * abs(accel_mps2) / gravity_mps2)
    return sigma_mps * sigma_mps + slip_part * slip_part


@njit(cache=True)
def _wheel_variances(p, v, a_model, kappa_f, kappa_r):
    r_f = measurement_variance(v, kappa_f, a_model, p[P_SIG_F], p[P_KSLIP],
                               p[P_KACC_F] if a_model < 0.0 else 0.0, p[P_G])
    r_r = measurement_variance(v, kappa_r, a_model, p[P_SIG_R], p[P_KSLIP], p[P_KACC_R], p[P_G])
    return r_f, r_r


@njit(cache=True)
def pulse_lag_s(omega_radps: float, pulses_per_rev: float, dt_s: float, max_lag_s: float) -> float:
    """Age of a pulse-period speed at the first tick after its edge: pi/(N omega) + dt/2, capped."""
    if pulses_per_rev <= 0.0:
        return 0.0
    w = abs(omega_radps)
    if w * max_lag_s * pulses_per_rev <= math.pi:
        return max_lag_s
    lag = math.pi / (pulses_per_rev * w) + 0.5 * dt_s
    return lag if lag < max_lag_s else max_lag_s


@njit(cache=True)
def preprocess_wheel(p, i, omega_radps, radius_m, h, accel_est_mps2, last_omega):
    """(z m/s, new) for wheel i (0 front, 1 rear): hold detection and lag compensation.
    Updates last_omega[i]."""
    held = p[P_SKIP_HELD] != 0.0 and omega_radps == last_omega[i]
    last_omega[i] = omega_radps
    npr = p[P_NPR_F] if i == 0 else p[P_NPR_R]
    lag = pulse_lag_s(omega_radps, npr, p[P_DT], p[P_MAXLAG])
    return omega_radps * radius_m + h * accel_est_mps2 * lag, not held


def process_noise(dt: float, q_a: float, q_b: float) -> np.ndarray:
    return np.array([[q_a * dt + q_b * dt ** 3 / 3.0, q_b * dt ** 2 / 2.0],
                     [q_b * dt ** 2 / 2.0, q_b * dt]])


@njit(cache=True)
def _gate(p, i, new, nis, reject_count):
    """Use this wheel's sample? Updates the rejection counter (ticks since the first rejection)."""
    if not new:
        if reject_count[i] > 0:
            reject_count[i] += 1
        return False
    if nis > p[P_GATE] and reject_count[i] < p[P_MAXREJ]:
        reject_count[i] += 1
        return False
    reject_count[i] = 0
    return True


# ----------------------------------------------------------------------------- numba filter
@njit(cache=True)
def wheel_kf_step(x, P, reject_count, last_omega, p, a_model, omega_f, omega_r, radius_f, radius_r,
                  h_f, h_r, kappa_f, kappa_r, out):
    """One predict + gated update, in place on x (2,), P (2,2), reject_count (2,) int64 and
    last_omega (2,) float (start NaN).

    omega_f, omega_r: wheel-speed channels, rad/s. radius_f, radius_r: rolling radii, m.
    h_f, h_r: measurement gains g_i (1 + kappa_i). kappa_f, kappa_r: the model's slips.
    out (N_OUT,) receives the prior innovations, variances, NIS, used/new flags and the joint NIS.
    """
    dt = p[P_DT]
    q_a = p[P_QA]
    q_b = p[P_QB]
    # predict: x = F x + B a, P = F P F' + Q with F = [[1, dt], [0, 1]], B = [dt, 0]
    x0 = x[0] + dt * (x[1] + a_model)
    x1 = x[1]
    p00 = P[0, 0] + dt * (P[1, 0] + P[0, 1]) + dt * dt * P[1, 1] + q_a * dt + q_b * dt * dt * dt / 3.0
    p01 = P[0, 1] + dt * P[1, 1] + q_b * dt * dt / 2.0
    p10 = P[1, 0] + dt * P[1, 1] + q_b * dt * dt / 2.0
    p11 = P[1, 1] + q_b * dt

    a_est = a_model + x1
    z_f, new_f = preprocess_wheel(p, 0, omega_f, radius_f, h_f, a_est, last_omega)
    z_r, new_r = preprocess_wheel(p, 1, omega_r, radius_r, h_r, a_est, last_omega)
    r_f, r_r = _wheel_variances(p, x0, a_model, kappa_f, kappa_r)
    # prior innovations and their variances (per wheel and joint)
    y_f = z_f - h_f * x0
    y_r = z_r - h_r * x0
    s_f = h_f * h_f * p00 + r_f
    s_r = h_r * h_r * p00 + r_r
    s_fr = h_f * h_r * p00
    nis_f = y_f * y_f / s_f
    nis_r = y_r * y_r / s_r
    det = s_f * s_r - s_fr * s_fr
    out[O_NIS_JOINT] = (s_r * y_f * y_f - 2.0 * s_fr * y_f * y_r + s_f * y_r * y_r) / det
    if not (new_f and new_r):
        out[O_NIS_JOINT] = np.nan
    out[O_Y_F] = y_f
    out[O_S_F] = s_f
    out[O_NIS_F] = nis_f if new_f else np.nan
    out[O_Y_R] = y_r
    out[O_S_R] = s_r
    out[O_NIS_R] = nis_r if new_r else np.nan
    out[O_NEW_F] = 1.0 if new_f else 0.0
    out[O_NEW_R] = 1.0 if new_r else 0.0

    for i in range(2):
        if i == 0:
            use = _gate(p, 0, new_f, nis_f, reject_count)
            z, h, r = z_f, h_f, r_f
        else:
            use = _gate(p, 1, new_r, nis_r, reject_count)
            z, h, r = z_r, h_r, r_r
        if use:
            # scalar update with H = [h, 0], Joseph form P = (I-KH) P (I-KH)' + K r K'
            y = z - h * x0
            s = h * h * p00 + r
            k0 = p00 * h / s
            k1 = p10 * h / s
            x0 += k0 * y
            x1 += k1 * y
            a00 = 1.0 - k0 * h
            a10 = -k1 * h
            # M = (I-KH) P, with I-KH = [[a00, 0], [a10, 1]]
            m00 = a00 * p00
            m01 = a00 * p01
            m10 = a10 * p00 + p10
            m11 = a10 * p01 + p11
            # (I-KH) P (I-KH)' + K r K'
            n00 = m00 * a00 + k0 * r * k0
            n01 = m00 * a10 + m01 + k0 * r * k1
            n10 = m10 * a00 + k1 * r * k0
            n11 = m10 * a10 + m11 + k1 * r * k1
            p00, p01, p10, p11 = n00, n01, n10, n11
        if i == 0:
            out[O_USED_F] = 1.0 if use else 0.0
        else:
            out[O_USED_R] = 1.0 if use else 0.0
    x[0] = x0
    x[1] = x1
    P[0, 0] = p00
    P[0, 1] = p01
    P[1, 0] = p10
    P[1, 1] = p11


@njit(cache=True)
def run_wheel_kf(p, x_init, P_init, a_model, omega_f, omega_r, radius_f, radius_r, h_f, h_r,
                 kappa_f, kappa_r):
    """Batch run over arrays (n,). Returns (x (n,2), P diag (n,2), out (n, N_OUT))."""
    n = a_model.shape[0]
    x = x_init.copy()
    P = P_init.copy()
    rej = np.zeros(2, dtype=np.int64)
    last = np.full(2, np.nan)
    xs = np.empty((n, 2))
    ps = np.empty((n, 2))
    outs = np.empty((n, N_OUT))
    out = np.empty(N_OUT)
    for k in range(n):
        wheel_kf_step(x, P, rej, last, p, a_model[k], omega_f[k], omega_r[k], radius_f[k],
                      radius_r[k], h_f[k], h_r[k], kappa_f[k], kappa_r[k], out)
        xs[k, 0] = x[0]
        xs[k, 1] = x[1]
        ps[k, 0] = P[0, 0]
        ps[k, 1] = P[1, 1]
        outs[k, :] = out
    return xs, ps, outs


@dataclass
class WheelSpeedKFResult:
    """One step's result. Innovations are prior (predicted) ones, m/s; variances (m/s)^2.
    NIS is NaN for a held (not new) pulse-sensor sample."""
    speed_mps: float
    accel_bias_mps2: float
    speed_sigma_mps: float
    innovation_front_mps: float
    innovation_rear_mps: float
    innovation_var_front: float
    innovation_var_rear: float
    nis_front: float
    nis_rear: float
    nis_joint: float
    used_front: bool
    used_rear: bool
    new_front: bool
    new_rear: bool


class _KFBase:
    params: WheelSpeedKFParams

    @staticmethod
    def gains(kappa_front: float, kappa_rear: float, speed_ratio_front: float,
              speed_ratio_rear: float) -> tuple[float, float]:
        return speed_ratio_front * (1.0 + kappa_front), speed_ratio_rear * (1.0 + kappa_rear)


class WheelSpeedKF(_KFBase):
    """The runtime filter (numba core). Units: m/s, m/s^2, rad/s, m.

    ``step(a_model_mps2, wheel_front_radps, wheel_rear_radps, rolling_radius_front_m,
    rolling_radius_rear_m, kappa_front=0, kappa_rear=0, speed_ratio_front=1, speed_ratio_rear=1)``
    """

    def __init__(self, params: WheelSpeedKFParams, speed_mps: float = 0.0, bias_mps2: float = 0.0):
        self.params = params
        self._p = params.packed()
        self.x = np.array([speed_mps, bias_mps2], dtype=float)
        self.P = params.initial_covariance()
        self.reject_count = np.zeros(2, dtype=np.int64)
        self.last_omega = np.full(2, np.nan)
        self.out = np.zeros(N_OUT)

    @property
    def speed_mps(self) -> float:
        return float(self.x[0])

    def step(self, a_model_mps2: float, wheel_front_radps: float, wheel_rear_radps: float,
             rolling_radius_front_m: float, rolling_radius_rear_m: float, kappa_front: float = 0.0,
             kappa_rear: float = 0.0, speed_ratio_front: float = 1.0,
             speed_ratio_rear: float = 1.0) -> WheelSpeedKFResult:
        h_f, h_r = self.gains(kappa_front, kappa_rear, speed_ratio_front, speed_ratio_rear)
        wheel_kf_step(self.x, self.P, self.reject_count, self.last_omega, self._p, a_model_mps2,
                      wheel_front_radps, wheel_rear_radps, rolling_radius_front_m,
                      rolling_radius_rear_m, h_f, h_r, kappa_front, kappa_rear, self.out)
        return _result(self.x, self.P, self.out)


class FilterpyWheelSpeedKF(_KFBase):
    """The same filter on filterpy.kalman.KalmanFilter (reference implementation, slower)."""

    def __init__(self, params: WheelSpeedKFParams, speed_mps: float = 0.0, bias_mps2: float = 0.0):
        from filterpy.kalman import KalmanFilter

        self.params = params
        dt = params.dt_s
        kf = KalmanFilter(dim_x=2, dim_z=1, dim_u=1)
        kf.x = np.array([[speed_mps], [bias_mps2]], dtype=float)
        kf.P = params.initial_covariance()
        kf.F = np.array([[1.0, dt], [0.0, 1.0]])
        kf.B = np.array([[dt], [0.0]])
        kf.Q = process_noise(dt, params.q_accel_m2ps3, params.q_bias_m2ps5)
        self.kf = kf
        self.reject_count = np.zeros(2, dtype=np.int64)
        self.last_omega = np.full(2, np.nan)
        self._p = params.packed()

    @property
    def speed_mps(self) -> float:
        return float(self.kf.x[0, 0])

    def step(self, a_model_mps2: float, wheel_front_radps: float, wheel_rear_radps: float,
             rolling_radius_front_m: float, rolling_radius_rear_m: float, kappa_front: float = 0.0,
             kappa_rear: float = 0.0, speed_ratio_front: float = 1.0,
             speed_ratio_rear: float = 1.0) -> WheelSpeedKFResult:
        kf, p = self.kf, self._p
        h = self.gains(kappa_front, kappa_rear, speed_ratio_front, speed_ratio_rear)
        kf.predict(u=np.array([[a_model_mps2]]))
        v, b = float(kf.x[0, 0]), float(kf.x[1, 0])
        zf, new_f = preprocess_wheel(p, 0, wheel_front_radps, rolling_radius_front_m, h[0],
                                     a_model_mps2 + b, self.last_omega)
        zr, new_r = preprocess_wheel(p, 1, wheel_rear_radps, rolling_radius_rear_m, h[1],
                                     a_model_mps2 + b, self.last_omega)
        z, new = (zf, zr), (new_f, new_r)
        r = _wheel_variances(p, v, a_model_mps2, kappa_front, kappa_rear)
        H = np.array([[h[0], 0.0], [h[1], 0.0]])
        S = H @ kf.P @ H.T + np.diag(r)
        y = np.array(z) - H[:, 0] * v
        out = np.zeros(N_OUT)
        out[O_NIS_JOINT] = float(y @ np.linalg.solve(S, y)) if all(new) else np.nan
        out[[O_Y_F, O_Y_R]] = y
        out[[O_S_F, O_S_R]] = np.diag(S)
        nis = y ** 2 / np.diag(S)
        out[[O_NIS_F, O_NIS_R]] = np.where(new, nis, np.nan)
        out[[O_NEW_F, O_NEW_R]] = new
        for i in range(2):
            use = _gate(p, i, new[i], nis[i], self.reject_count)
            if use:
                kf.update(np.array([[z[i]]]), R=np.array([[r[i]]]), H=H[i:i + 1])
            out[O_USED_F if i == 0 else O_USED_R] = float(use)
        return _result(kf.x[:, 0], kf.P, out)


def _result(x, P, out) -> WheelSpeedKFResult:
    return WheelSpeedKFResult(
        float(x[0]), float(x[1]), float(np.sqrt(P[0, 0])),
        float(out[O_Y_F]), float(out[O_Y_R]), float(out[O_S_F]), float(out[O_S_R]),
        float(out[O_NIS_F]), float(out[O_NIS_R]), float(out[O_NIS_JOINT]),
        bool(out[O_USED_F]), bool(out[O_USED_R]), bool(out[O_NEW_F]), bool(out[O_NEW_R]))
