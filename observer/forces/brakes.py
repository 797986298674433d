"""Brakes: wheel torque proportional to hydraulic pressure (6.6.10, 6.6.11).

The thesis found "proportional constants ... by matching deceleration rates" rather than from disc and
pad data; the constants are therefore per-wheel parameters, torque per bar. The torque opposes the
wheel's rotation::

    T_w = -k_w p_w sign_eps(u_w)         (N m about the spin axis, + increases u5/u6)

sign_eps is sign() made linear over |u_w| < w_eps so that a stopped wheel is held by a bounded,
continuous torque (a stiff viscous hold) instead of a discontinuity. Its slope k p / w_eps over the
wheel spin inertia must stay well inside the 800 Hz step's stability region; the config says why it is
what it is. Pressure below zero (sensor offset) is treated as zero.
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from observer.config import ConfigNode
from observer.forces.tables import smooth_sign


@dataclass(frozen=True)
class BrakeParams:
    front_nm_per_bar: float
    rear_nm_per_bar: float
    hold_speed_radps: float

    @classmethod
    def from_config(cls, node: ConfigNode) -> "BrakeParams":
        return cls(node.number("front_nm_per_bar", ge=0.0), node.number("rear_nm_per_bar", ge=0.0),
                   node.number("hold_speed_radps", gt=0.0))

    def torques_nm(self, p_front_bar: float, p_rear_bar: float, u5: float, u6: float):
        return brake_torques(p_front_bar, p_rear_bar, u5, u6, self.front_nm_per_bar,
                             self.rear_nm_per_bar, self.hold_speed_radps)


@njit(cache=True)
def brake_torques(p_front_bar, p_rear_bar, u5, u6, k_front, k_rear, w_eps):
    """(T_front, T_rear) brake torques (N m, + increases u5/u6) for pressures in bar."""
    tf = -k_front * max(p_front_bar, 0.0) * smooth_sign(u5, w_eps)
    tr = -k_rear * max(p_rear_bar, 0.0) * smooth_sign(u6, w_eps)
    return tf, tr
