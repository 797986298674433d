"""KinematicObserver: a small, real, kinematic baseline estimator. NOT the thesis observer.

It exists so the daemon has a genuine core to drive before the model-based observer (issue 7,
registered as ``thesis``) is in. It estimates only what follows from kinematics, and returns NaN
for everything that needs the multibody/tyre model (tyre forces, slip angles, steer angle).
Signs: ISO 8855 (ARCHITECTURE.md): x forward, y left, z up; roll > 0 leaning right; yaw
counter-clockwise from above.

Maths, per 800 Hz tick (dt = 1/800 s):

* Reference speed: v = Omega_f r_f (front wheel, not driven); when the front brake pressure is above
  ``brake_reference_bar`` the front may be slipping, so v = max(Omega_f r_f, Omega_r r_r).
* Slip ratios (MF ISO definition kappa = (Omega r - v) / v): kappa_f, kappa_r against v; NaN below
  ``min_speed_mps``. With v from the front wheel, kappa_f is 0 except under front braking: this is a
  front-versus-rear slip ratio, not a ground-truth one.
* Roll: the IMU is on the main frame, rolled by phi. For roll about x only, body rates are
  w_y = psi_dot sin(phi), w_z = psi_dot cos(phi), so the world yaw rate is
  psi_dot = w_y sin(phi) + w_z cos(phi). In a steady turn tan(phi) = -v psi_dot / g (a right turn,
  psi_dot < 0, leans right, phi > 0). A complementary filter blends the integrated roll-rate gyro
  (high frequency) with that steady-turn roll (low frequency):
  phi <- a (phi + w_x dt) + (1 - a) atan(-v psi_dot / g),  a = tau / (tau + dt).
* Heading and position by dead reckoning: psi += psi_dot dt (wrapped to (-pi, pi]),
  x += v cos(psi) dt, y += v sin(psi) dt, starting at 0.
* TC/ABS: this core does not intervene: tc_torque_reduction_nm = 0, abs factors = 1.
"""
from __future__ import annotations

import math

from observer.api import ESTIMATE_NAMES, Sample

_NAN = float("nan")


class KinematicObserver:
    """Baseline core: wheel-speed speed, complementary-filter roll, dead-reckoned pose."""

    def __init__(self, rolling_radius_front_m: float, rolling_radius_rear_m: float, roll_tau_s: float,
                 g_mps2: float, min_speed_mps: float, brake_reference_bar: float, period_s: float = 1 / 800):
        self.r_f = rolling_radius_front_m
        self.r_r = rolling_radius_rear_m
        self.tau = roll_tau_s
        self.g = g_mps2
        self.v_min = min_speed_mps
        self.brake_ref = brake_reference_bar
        self.dt = period_s
        self._idx: tuple[int, ...] | None = None
        self.reset()

    @classmethod
    def from_config(cls, node=None) -> "KinematicObserver":
        """Build from the daemon's ``observer`` node (its ``kinematic`` child); defaults: configs/daemon.yaml."""
        if node is None:
            from observer.config import config_path, load_yaml
            node = load_yaml(config_path("daemon.yaml")).child("observer")
        k = node.child("kinematic")
        return cls(rolling_radius_front_m=k.number("rolling_radius_front_m", gt=0),
                   rolling_radius_rear_m=k.number("rolling_radius_rear_m", gt=0),
                   roll_tau_s=k.number("roll_tau_s", gt=0), g_mps2=k.number("g_mps2", gt=0),
                   min_speed_mps=k.number("min_speed_mps", gt=0),
                   brake_reference_bar=k.number("brake_reference_bar", ge=0))

    def reset(self) -> None:
        self.roll = 0.0
        self.yaw = 0.0
        self.x = 0.0
        self.y = 0.0
        self.last_tick: int | None = None

    def step(self, sample: Sample) -> dict[str, float]:
        if self._idx is None:
            ix = sample.index
            self._idx = tuple(ix[n] for n in ("wheel_front_radps", "wheel_rear_radps", "brake_front_bar",
                                              "wx_radps", "wy_radps", "wz_radps"))
        i_wf, i_wr, i_bf, i_wx, i_wy, i_wz = self._idx
        val = sample.values
        # A lost tick still advances time: integrate over the real elapsed ticks.
        n_ticks = 1 if self.last_tick is None else max(1, sample.tick - self.last_tick)
        self.last_tick = sample.tick
        dt = n_ticks * self.dt

        v_f = val[i_wf] * self.r_f
        v_r = val[i_wr] * self.r_r
        v = max(v_f, v_r) if val[i_bf] > self.brake_ref else v_f
        if v > self.v_min:
            kappa_f = (v_f - v) / v
            kappa_r = (v_r - v) / v
        else:
            kappa_f = kappa_r = _NAN

        c, s = math.cos(self.roll), math.sin(self.roll)
        yaw_rate = val[i_wy] * s + val[i_wz] * c
        roll_ref = math.atan(-v * yaw_rate / self.g) if v > self.v_min else 0.0
        a = self.tau / (self.tau + dt)
        self.roll = a * (self.roll + val[i_wx] * dt) + (1.0 - a) * roll_ref

        self.yaw = math.remainder(self.yaw + yaw_rate * dt, 2.0 * math.pi)
        self.x += v * math.cos(self.yaw) * dt
        self.y += v * math.sin(self.yaw) * dt

        out = dict.fromkeys(ESTIMATE_NAMES, _NAN)
        out.update(speed_mps=v, roll_rad=self.roll, yaw_rad=self.yaw, x_m=self.x, y_m=self.y,
                   slip_ratio_front=kappa_f, slip_ratio_rear=kappa_r, tc_torque_reduction_nm=0.0,
                   abs_front_factor=1.0, abs_rear_factor=1.0, yaw_rate_radps=yaw_rate)
        return out
