"""The truth-signal interface: what the plant must provide for the sensor models to measure.

All arrays are sampled on one uniform time grid at the plant's output rate (1600 Hz, the IMU's
internal rate; configs/sensors.yaml logger.truth_rate_hz). Axes ISO 8855 (ARCHITECTURE.md). Frame A is
the main frame; "A axes" are x forward, y left, z up fixed to it. Points on A are in the bike's
reference pose (configs/bikes/README.md: rear tyre contact at the origin).

Field                          shape   unit     meaning
t_s                            (N,)    s        uniform, strictly increasing
omega_a_radps                  (N, 3)  rad/s    angular velocity of A, in A axes (what an ideal gyro reads)
specific_force_ref_a_mps2      (N, 3)  m/s^2    specific force (acceleration minus gravity) of the point
                                                ``ref_point_a_m`` of A, in A axes (an ideal accelerometer
                                                there: reads +g on z when at rest upright)
ref_point_a_m                  (3,)    m        where ``specific_force_ref`` is given (may be the IMU point)
alpha_a_radps2                 (N, 3)  rad/s^2  angular acceleration of A in A axes (None: differentiated)
wheel_front_rad, wheel_rear_rad (N,)   rad      cumulative wheel rotation angles q5, q6 (forward positive)
crank_rad                      (N,)    rad      cumulative crankshaft angle (forward positive)
output_shaft_rad               (N,)    rad      cumulative gearbox output shaft angle (None: rear wheel
                                                angle x final ratio, i.e. chain taut)
fork_extension_m               (N,)    m        q1, front suspension extension from fully compressed
swingarm_rad                   (N,)    rad      q2, swing-arm angle (positive = rear axle down)
steer_rad                      (N,)    rad      q11, steer angle about the steering axis, positive left
brake_front_bar, brake_rear_bar (N,)   bar      hydraulic pressures at the sensors
throttle                       (N,)    -        throttle opening 0..1
gear                           (N,)    -        engaged gear, 0 = neutral (truth only; the logged gear
                                                channel is calculated by the gear assistant, 6.6.3)
x_m, y_m                       (N,)    m        ground-plane position (track ENU frame) of the point
                                                ``position_point_a_m`` of A (default: ref_point_a_m)
position_point_a_m             (3,)    m        the point x_m, y_m refer to (None: ref_point_a_m); only
                                                the GPS antenna lever arm uses it
z_m                            (N,)    m        height of the road under the bike (None: 0)
yaw_rad, roll_rad, pitch_rad   (N,)    rad      attitude of A: R = Rz(yaw) Rx(roll) Ry(pitch);
                                                yaw CCW from east in the track frame; pitch None: 0
speed_mps                      (N,)    m/s      ground speed (horizontal) of the bike
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

_VECTORS = ("omega_a_radps", "specific_force_ref_a_mps2", "alpha_a_radps2")
_OPTIONAL = ("alpha_a_radps2", "output_shaft_rad", "z_m", "pitch_rad", "position_point_a_m")
_POINTS = ("ref_point_a_m", "position_point_a_m")


@dataclass
class TruthSignals:
    t_s: np.ndarray
    omega_a_radps: np.ndarray
    specific_force_ref_a_mps2: np.ndarray
    ref_point_a_m: np.ndarray
    wheel_front_rad: np.ndarray
    wheel_rear_rad: np.ndarray
    crank_rad: np.ndarray
    fork_extension_m: np.ndarray
    swingarm_rad: np.ndarray
    steer_rad: np.ndarray
    brake_front_bar: np.ndarray
    brake_rear_bar: np.ndarray
    throttle: np.ndarray
    gear: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    roll_rad: np.ndarray
    speed_mps: np.ndarray
    alpha_a_radps2: np.ndarray | None = None
    output_shaft_rad: np.ndarray | None = None
    z_m: np.ndarray | None = None
    pitch_rad: np.ndarray | None = None
    position_point_a_m: np.ndarray | None = None

    def __post_init__(self):
        self.validate()

    @property
    def n(self) -> int:
        return len(self.t_s)

    @property
    def rate_hz(self) -> float:
        return float((self.n - 1) / (self.t_s[-1] - self.t_s[0]))

    def validate(self, rate_hz: float | None = None) -> None:
        """Shapes, finiteness and a uniform time grid; errors name the field (and the first bad sample)."""
        t = np.asarray(self.t_s, dtype=float)
        if t.ndim != 1 or len(t) < 1:
            raise ValueError("truth field 't_s': expected a 1-D array of at least 1 sample")
        n = len(t)
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None:
                if f.name in _OPTIONAL:
                    continue
                raise ValueError(f"truth field '{f.name}' is required")
            a = np.asarray(v, dtype=float)
            want = (3,) if f.name in _POINTS else ((n, 3) if f.name in _VECTORS else (n,))
            if a.shape != want:
                raise ValueError(f"truth field '{f.name}': expected shape {want}, got {a.shape}")
            bad = np.flatnonzero(~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)) if a.ndim else []
            if len(bad):
                raise ValueError(f"truth field '{f.name}': non-finite value at sample {bad[0]} "
                                 f"(t = {t[min(bad[0], n - 1)]:.6f} s)")
            setattr(self, f.name, a)
        dt = np.diff(t)
        if np.any(dt <= 0):
            i = int(np.flatnonzero(dt <= 0)[0])
            raise ValueError(f"truth field 't_s': not strictly increasing at sample {i + 1}")
        if n < 2:
            return
        h = (t[-1] - t[0]) / (n - 1)
        if np.max(np.abs(dt - h)) > 1e-6 * h + 1e-12:
            i = int(np.argmax(np.abs(dt - h)))
            raise ValueError(f"truth field 't_s': not uniform (step {dt[i]:.9g} s at sample {i + 1}, mean {h:.9g} s)")
        if rate_hz is not None and abs(1.0 / h - rate_hz) > 1e-6 * rate_hz:
            raise ValueError(f"truth field 't_s': rate {1.0 / h:.6g} Hz, the sensors expect {rate_hz:g} Hz")

    @property
    def position_point(self) -> np.ndarray:
        return self.ref_point_a_m if self.position_point_a_m is None else self.position_point_a_m

    # -- chunks (streaming) -----------------------------------------------------------------
    def per_sample_fields(self) -> tuple[str, ...]:
        return tuple(f.name for f in fields(self) if f.name not in _POINTS and getattr(self, f.name) is not None)

    def slice(self, i0: int, i1: int) -> "TruthSignals":
        kw = {name: getattr(self, name)[i0:i1] for name in self.per_sample_fields()}
        return TruthSignals(ref_point_a_m=self.ref_point_a_m, position_point_a_m=self.position_point_a_m, **kw)

    def concat(self, other: "TruthSignals") -> "TruthSignals":
        kw = {name: np.concatenate([getattr(self, name), getattr(other, name)]) for name in self.per_sample_fields()}
        return TruthSignals(ref_point_a_m=self.ref_point_a_m, position_point_a_m=self.position_point_a_m, **kw)

    def resample(self, t_query: np.ndarray) -> "TruthSignals":
        """Every signal at the query times (linear; held before the first and after the last sample;
        the gear zero-order held); the result carries t_query as its time base."""
        t = self.t_s
        kw = {"t_s": np.asarray(t_query, dtype=float)}
        for name in self.per_sample_fields():
            if name == "t_s":
                continue
            v = getattr(self, name)
            if v.ndim == 2:
                kw[name] = np.column_stack([np.interp(t_query, t, v[:, i]) for i in range(v.shape[1])])
            elif name == "gear":
                kw[name] = v[np.clip(np.searchsorted(t, t_query, side="right") - 1, 0, len(t) - 1)]
            else:
                kw[name] = np.interp(t_query, t, v)
        return TruthSignals(ref_point_a_m=self.ref_point_a_m, position_point_a_m=self.position_point_a_m, **kw)


def rotation_n_a(yaw, roll, pitch=None) -> np.ndarray:
    """(N, 3, 3) rotation from A axes to the ground frame: R = Rz(yaw) Rx(roll) Ry(pitch)."""
    yaw = np.asarray(yaw, dtype=float)
    roll = np.asarray(roll, dtype=float)
    pitch = np.zeros_like(yaw) if pitch is None else np.asarray(pitch, dtype=float)
    cy, sy, cr, sr, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    rz = np.zeros(yaw.shape + (3, 3))
    rz[..., 0, 0], rz[..., 0, 1], rz[..., 1, 0], rz[..., 1, 1], rz[..., 2, 2] = cy, -sy, sy, cy, 1
    rx = np.zeros_like(rz)
    rx[..., 0, 0], rx[..., 1, 1], rx[..., 1, 2], rx[..., 2, 1], rx[..., 2, 2] = 1, cr, -sr, sr, cr
    ry = np.zeros_like(rz)
    ry[..., 0, 0], ry[..., 0, 2], ry[..., 1, 1], ry[..., 2, 0], ry[..., 2, 2] = cp, sp, 1, -sp, cp
    return rz @ rx @ ry


def specific_force_from_kinematics(accel_n_mps2, yaw, roll, pitch=None, g_mps2: float = 9.81) -> np.ndarray:
    """Helper for the plant: f_A = R^T (a_N - g_N), g_N = (0, 0, -g), for a point's ground-frame
    acceleration a_N (N, 3)."""
    r = rotation_n_a(yaw, roll, pitch)
    f_n = np.asarray(accel_n_mps2, dtype=float) + np.array([0.0, 0.0, g_mps2])
    return np.einsum("nji,nj->ni", r, f_n)
