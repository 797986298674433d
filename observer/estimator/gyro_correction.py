"""Rate-gyro steering correction and the roll correction channel (thesis 4.11-4.12, Fig. 4.36).

With the road speed corrected by the wheel-speed Kalman filter, the model's orientation is kept on
the real bike's by steering it: the rate-gyro errors at the IMU (measured minus modelled frame-A
rates) times gains g1 > g2, g3 drive the rider steering torque input Tsteer (u_in[19]). Because the
gyro rates, not their integrals, are used, roll does not drift (4.12); g2 and g3 are lower than g1
because w2 and w3 carry engine vibration (Fig. 4.16) and raising them adds noise.

Errors in ISO axes of frame A (x forward, y left, z up):  e = w_measured - w_model (rad/s).
Steering torque, positive steering to the left (layout.py), N m:

    T = g1 e_x  -  g2 e_z  -  g3 sin(roll) e_y  +  k_roll (roll_ref - roll_model)

Signs from counter-steering: a positive (left) steering torque rolls the bike to the right, i.e.
increases roll (positive = leaning right). So a roll-rate deficit of the model (e_x > 0) needs T > 0.
In a turn, body rates carry the yaw rate psi': w_z = cos(roll) psi', w_y = sin(roll) psi' (+ pitch
rate). A model that turns left too little (e_psi > 0) must lean further left, so T = -k e_psi:
hence -g2 e_z, and -g3 sin(roll) e_y, which has the same sign for either lean and is zero upright,
where e_y is only suspension pitch (not a steering matter). The roll channel acts like the thesis's
roll PID (4.12) proportional term; g1 is its derivative term.

e_y and e_z pass a first-order low-pass (time constant lowpass_tau_s) against the engine-vibration
lines (w2, w3 strongly correlated with engine speed, Fig. 4.16; 211 Hz and its half order at 12,670
rpm, 4.6). The total is limited to +-max_torque_nm.

``roll_reference_rad`` gives a roll reference from speed, yaw rate and (when usable) the
accelerometers, for the roll channel (C row 8): the resultant of gravity and centripetal acceleration
leans at atan(-v psi' / g) (ISO: right turn psi' < 0, roll > 0), and the bike leans further by
theta with tan(theta) = a_y / a_z (Fig. 4.15, the accelerometers measure the resultant in the bike
frame): roll = atan(-v psi'/g) + atan(a_y/a_z). Steady-turn, level-road approximation.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from observer.config import ConfigNode, config_path, load_yaml

G1, G2, G3, K_ROLL, ALPHA_LP, MAX_T = range(6)


@njit(cache=True)
def steering_correction_step(state, gains, e_x, e_y, e_z, roll_rad, roll_error_rad):
    """One step. state (2,): low-passed (e_y, e_z), updated in place. Returns T (N m).

    gains (6,): g1, g2, g3 (N m s/rad), k_roll (N m/rad), alpha = dt/(tau+dt), max torque (N m).
    roll_error_rad NaN -> no roll channel this step.
    """
    a = gains[ALPHA_LP]
    state[0] += a * (e_y - state[0])
    state[1] += a * (e_z - state[1])
    t = gains[G1] * e_x - gains[G2] * state[1] - gains[G3] * math.sin(roll_rad) * state[0]
    if roll_error_rad == roll_error_rad:
        t += gains[K_ROLL] * roll_error_rad
    m = gains[MAX_T]
    if t > m:
        return m
    if t < -m:
        return -m
    return t


@njit(cache=True)
def yaw_rate_from_gyros(wy_radps: float, wz_radps: float, roll_rad: float) -> float:
    """Yaw rate about the ground vertical from the frame-A gyros, pitch neglected:
    psi' = sin(roll) w_y + cos(roll) w_z (inverts w_y = sin psi', w_z = cos psi')."""
    return math.sin(roll_rad) * wy_radps + math.cos(roll_rad) * wz_radps


@njit(cache=True)
def roll_reference_rad(speed_mps: float, yaw_rate_radps: float, gravity_mps2: float,
                       ay_mps2: float, az_mps2: float) -> float:
    """Roll (ISO, + leaning right) in a steady turn: atan(-v psi'/g) + atan(a_y/a_z).

    Pass ay = 0, az = 1 when the accelerometers are unusable (then the bike is taken to lean with
    the resultant, no rider offset)."""
    return math.atan(-speed_mps * yaw_rate_radps / gravity_mps2) + math.atan2(ay_mps2, az_mps2)


class SteeringCorrection:
    """``step(w_measured (3,), w_model (3,), roll_model_rad, roll_ref_rad=nan) -> T (N m)``.

    Attributes after a step: ``torque_nm``, ``error`` (e_x, e_y, e_z) in rad/s.
    """

    def __init__(self, g1: float, g2: float, g3: float, k_roll: float, lowpass_tau_s: float,
                 max_torque_nm: float, dt_s: float):
        if not (g1 > g2 >= 0 and g1 > g3 >= 0):
            raise ValueError(f"gyro gains need g1 > g2 >= 0 and g1 > g3 >= 0 (4.12), got {g1}, {g2}, {g3}")
        if k_roll < 0 or lowpass_tau_s < 0 or max_torque_nm <= 0 or dt_s <= 0:
            raise ValueError("k_roll >= 0, lowpass_tau_s >= 0, max_torque_nm > 0, dt_s > 0 required")
        self.gains = np.array([g1, g2, g3, k_roll, dt_s / (lowpass_tau_s + dt_s), max_torque_nm])
        self.state = np.zeros(2)
        self.error = np.zeros(3)
        self.torque_nm = 0.0

    @classmethod
    def from_config(cls, node: ConfigNode, dt_s: float) -> "SteeringCorrection":
        g1 = node.number("g1_nm_s_per_rad", gt=0)
        g2 = node.number("g2_nm_s_per_rad", ge=0, lt=g1)
        g3 = node.number("g3_nm_s_per_rad", ge=0, lt=g1)
        return cls(g1, g2, g3, node.number("k_roll_nm_per_rad", ge=0),
                   node.number("lowpass_tau_s", ge=0), node.number("max_torque_nm", gt=0), dt_s)

    @classmethod
    def load(cls, path=None) -> "SteeringCorrection":
        root = load_yaml(path or config_path("observer.yaml"))
        dt = 1.0 / root.child("wheel_speed_kf").number("rate_hz", gt=0)
        return cls.from_config(root.child("steering_correction"), dt)

    def reset(self) -> None:
        self.state[:] = 0.0
        self.torque_nm = 0.0

    def step(self, w_measured, w_model, roll_model_rad: float, roll_ref_rad: float = float("nan")) -> float:
        e = self.error
        for i in range(3):
            e[i] = w_measured[i] - w_model[i]
        self.torque_nm = float(steering_correction_step(
            self.state, self.gains, e[0], e[1], e[2], roll_model_rad, roll_ref_rad - roll_model_rad))
        return self.torque_nm
