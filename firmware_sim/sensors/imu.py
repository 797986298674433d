"""The 2D IMU on the headlight bracket (6.6.4): three accelerometers and three rate gyros, x forward,
y left, z up (ISO; right-hand rule for the gyros), sampled internally at 1600 Hz and averaged to the
800 Hz output (a two-sample moving average, decimated).

Accelerometers read the specific force at their own mount point r_imu on frame A. From the plant's
specific force at a reference point r_ref of the same rigid body (both in A axes), with r = r_imu - r_ref:

    f_imu = f_ref + alpha x r + omega x (omega x r)

(rigid-body transfer: in a steady turn at yaw rate psi_dot, an IMU above the roll axis also feels the
centripetal term of its own, larger, lateral distance from the turn centre). Then, in order, per
1600 Hz sample: mount misalignment (small rotation), engine vibration (effect imu_engine_vibration),
gyro bias (effect gyro_bias), white noise (sigma = noise density * sqrt(f_s / 2)), saturation at the
quantisation to the resolution, saturation at the range; finally the 2-sample average to 800 Hz.

Engine vibration (4.6; effect ``imu_engine_vibration``): lines at engine orders 0.5 and 1, phase-locked
to the crank angle theta, amplitude (source ~ f^p: p = 2 for a pure unbalance, larger by default since
the thesis saw bad data only at high engine speed) x (bracket transmissibility |H(f)|)

    |H(f)| = 1 / sqrt((1 - (f/fn)^2)^2 + (2 zeta f/fn)^2)
    a_line(t) = A_axis w_order (f_rot/f_ref)^p |H(order f_rot)| / |H(order f_ref)| sin(order theta + phase)

normalised so the 0.5-order line on z has amplitude ``amp_mps2`` at ``rpm_ref`` (the half order
dominates there because it sits on the bracket resonance, Fig. 4.18). The low-frequency error the notch
filters could not remove (Fig. 4.17) is modelled as vibration rectification: an offset proportional to
the squared normalised vibration amplitude, lagged by a first-order filter of ``lf_tau_s``.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from firmware_sim.effects import VibrationParams


def transfer_specific_force(f_ref, omega, alpha, r_m) -> np.ndarray:
    """f at a point offset r (A axes) from the reference point of the same rigid body."""
    r = np.broadcast_to(np.asarray(r_m, dtype=float), np.shape(f_ref))
    return f_ref + np.cross(alpha, r) + np.cross(omega, np.cross(omega, r))


def small_rotation(angles_rad) -> np.ndarray:
    """Rotation from A axes to the IMU's axes for misalignment (roll, pitch, yaw) = Rx Ry Rz, transposed."""
    r, p, y = angles_rad
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return (rx @ ry @ rz).T


def backward_rate(t_s: np.ndarray, x: np.ndarray, prev: tuple | None):
    """d x / dt by backward differences, continuing from ``prev`` = (t, x) of the previous chunk
    (the very first sample uses the forward difference). Chunking does not change the result."""
    t = np.asarray(t_s, dtype=float)
    x = np.asarray(x, dtype=float)
    if prev is None:
        tp, xp = t[:1] - (t[1] - t[0]), x[:1] - (x[1] - x[0])
    else:
        tp, xp = np.atleast_1d(float(prev[0])), np.asarray(prev[1], dtype=float).reshape((1,) + x.shape[1:])
    tt = np.concatenate([tp, t])
    xx = np.concatenate([xp, x])
    dt = np.diff(tt)
    return np.diff(xx, axis=0) / (dt[:, None] if x.ndim > 1 else dt)


def _transmissibility(f_hz, fn, zeta):
    u = f_hz / fn
    return 1.0 / np.sqrt((1 - u * u) ** 2 + (2 * zeta * u) ** 2)


def engine_vibration(t_s, crank_rad, omega_crank, vib: VibrationParams, lf_state=None):
    """(accel (N,3), gyro (N,3), lf_state) vibration at the truth rate, phase-locked to the crank.
    ``lf_state`` carries the low-frequency error filter between chunks (None: start settled)."""
    t = np.asarray(t_s, dtype=float)
    theta = np.asarray(crank_rad, dtype=float)
    f_rot = np.abs(omega_crank) / (2 * np.pi)               # engine rotation frequency, Hz
    f_ref = vib.rpm_ref / 60.0
    acc = np.zeros((len(t), 3))
    gyr = np.zeros((len(t), 3))
    axis_acc = np.array([vib.x_ratio, vib.y_ratio, 1.0]) * vib.amp_mps2
    axis_gyr = np.array([vib.gyro_x_ratio, 1.0, 1.0]) * vib.gyro_radps
    phase = np.array([0.4, 1.3, 0.0])                       # fixed, distinct phases per axis
    level = np.zeros_like(t)                                # normalised amplitude of the 0.5 line
    for order, weight in ((0.5, 1.0), (1.0, vib.order1_ratio)):
        h_ref = _transmissibility(order * f_ref, vib.bracket_hz, vib.bracket_zeta)
        # weight is the line's amplitude ratio at rpm_ref; the rpm dependence is (f/f_ref)^p |H(f)|
        a = weight * (f_rot / f_ref) ** vib.rpm_exponent * _transmissibility(order * f_rot, vib.bracket_hz,
                                                                             vib.bracket_zeta) / h_ref
        if order == 0.5:
            level = a
        s = np.sin(order * theta[:, None] + phase[None, :] + order)
        acc += a[:, None] * axis_acc[None, :] * s
        gyr += a[:, None] * axis_gyr[None, :] * s
    # low-frequency (rectified) error ~ level^2, first-order lag, exact discretisation
    dt = (t[-1] - t[0]) / (len(t) - 1)
    k = 1.0 - np.exp(-dt / vib.lf_tau_s)
    target = level * level
    zi = [(1.0 - k) * target[0]] if lf_state is None else lf_state
    lf, zf = lfilter([k], [1.0, -(1.0 - k)], target, zi=zi)
    acc[:, 1] += vib.lf_y_mps2 * lf
    acc[:, 2] += vib.lf_z_mps2 * lf
    return acc, gyr, zf


class Imu:
    """Stateful: ``process`` consumes consecutive truth chunks of even length (pairs of 1600 Hz
    samples) and returns the 800 Hz outputs for them; one chunk = the whole record."""

    def __init__(self, node, rng_accel: np.random.Generator, rng_gyro: np.random.Generator,
                 gyro_bias_radps=(0.0, 0.0, 0.0), vibration: VibrationParams | None = None,
                 mount_a_m=None):
        self.mount = node.array("mount_a_m", shape=(3,)) if mount_a_m is None else np.asarray(mount_a_m, float)
        self.fs = node.number("internal_rate_hz", gt=0)
        self.rot = small_rotation(np.radians(node.array("misalignment_deg", shape=(3,))))
        self.acc_range = node.number("accel_range_mps2", gt=0)
        self.gyr_range = node.number("gyro_range_radps", gt=0)
        self.acc_sigma = node.number("accel_noise_density_mps2_per_rthz", ge=0) * np.sqrt(self.fs / 2)
        self.gyr_sigma = node.number("gyro_noise_density_radps_per_rthz", ge=0) * np.sqrt(self.fs / 2)
        self.acc_res = node.number("accel_resolution_mps2", ge=0)
        self.gyr_res = node.number("gyro_resolution_radps", ge=0)
        self.rng_acc = rng_accel
        self.rng_gyr = rng_gyro
        self.bias = np.asarray(gyro_bias_radps, dtype=float)
        self.vibration = vibration
        self._prev_omega = None      # (t, omega) of the last sample seen: alpha by backward difference
        self._prev_crank = None      # (t, crank angle): engine speed for the vibration lines
        self._lf = None

    def ideal(self, truth):
        """Specific force and angular velocity at the mount, IMU axes, truth rate (no errors)."""
        r = self.mount - truth.ref_point_a_m
        alpha = truth.alpha_a_radps2
        if alpha is None:
            alpha = backward_rate(truth.t_s, truth.omega_a_radps, self._prev_omega)
        self._prev_omega = (truth.t_s[-1], truth.omega_a_radps[-1])
        f = transfer_specific_force(truth.specific_force_ref_a_mps2, truth.omega_a_radps, alpha, r)
        return f @ self.rot.T, truth.omega_a_radps @ self.rot.T

    def process(self, truth) -> dict[str, np.ndarray]:
        if abs(truth.rate_hz - self.fs) > 1e-6 * self.fs:
            raise ValueError(f"IMU samples at {self.fs:g} Hz internally; truth is at {truth.rate_hz:.6g} Hz")
        if truth.n % 2:
            raise ValueError("IMU: a truth chunk must hold whole pairs of 1600 Hz samples (even length)")
        f, w = self.ideal(truth)
        if self.vibration is not None:
            omega_crank = backward_rate(truth.t_s, truth.crank_rad, self._prev_crank)
            va, vg, self._lf = engine_vibration(truth.t_s, truth.crank_rad, omega_crank, self.vibration, self._lf)
            f = f + va
            w = w + vg
        self._prev_crank = (truth.t_s[-1], truth.crank_rad[-1])
        w = w + self.bias
        f = f + self.rng_acc.normal(0.0, self.acc_sigma, f.shape)
        w = w + self.rng_gyr.normal(0.0, self.gyr_sigma, w.shape)
        if self.acc_res > 0:
            f = np.round(f / self.acc_res) * self.acc_res
        if self.gyr_res > 0:
            w = np.round(w / self.gyr_res) * self.gyr_res
        f = np.clip(f, -self.acc_range, self.acc_range)      # saturation at the range
        w = np.clip(w, -self.gyr_range, self.gyr_range)
        f = 0.5 * (f[0::2] + f[1::2])          # 1600 Hz -> 800 Hz moving average (6.6.4)
        w = 0.5 * (w[0::2] + w[1::2])
        names = ("ax_mps2", "ay_mps2", "az_mps2", "wx_radps", "wy_radps", "wz_radps")
        cols = np.column_stack([f, w])
        return {nm: cols[:, i] for i, nm in enumerate(names)}
