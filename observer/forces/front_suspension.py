"""Front suspension: fork spring and damper force along the fork slide, u_in[8] "Ffork" (4.5.1).

The fork is the simple case of 4.5.1: "the suspension travel and the wheel travel q1 are one and the
same", so spring force is a function of q1 and damping force a function of u1. The thesis stores both
as vectors at initialisation and looks them up; here the spring is evaluated in closed form (cheaper than
a table) and the damper is a table.

Coordinates (observer/model/layout.py): q1 = fork extension from full compression (m), u1 = dq1/dt
(positive = extending, i.e. rebound). The fork stroke sensor (6.6.7) reads compression from full
extension, zeroed with the wheel off the ground::

    s = travel - q1                     stroke from full extension, m (sensor: fork_mm = 1000 s)

Force (positive = extends the fork, acts on C, reaction on F; the model applies both)::

    Ffork = F_spring(s) - F_damp(u1)

F_spring is observer.forces.spring (preload, top-out spring, bump rubber, hard stops). F_damp(v) is the
damper table: force with the sign of the fork speed v (rebound positive), both fork legs together,
interpolated linearly and extrapolated linearly beyond the table (a damper keeps its high-speed slope).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from observer.config import ConfigNode
from observer.forces.spring import S_MAX, SpringParams, spring_force_n
from observer.forces.tables import check_damper_table, interp1_linext


@dataclass(frozen=True)
class FrontSuspensionParams:
    spring: SpringParams
    damping_speed_mps: np.ndarray      # fork speed, positive = extension (rebound)
    damping_force_n: np.ndarray        # resisting force, same sign as the speed

    @classmethod
    def from_config(cls, node: ConfigNode) -> "FrontSuspensionParams":
        spring = SpringParams.from_config(node.child("spring"))
        damp = node.child("damping")
        v, f = check_damper_table(damp)
        return cls(spring, v, f)

    @property
    def spring_array(self) -> np.ndarray:
        return self.spring.as_array()

    def fork_force_n(self, q1_m: float, u1_mps: float) -> float:
        return float(fork_force_n(q1_m, u1_mps, self.spring_array, self.damping_speed_mps,
                                  self.damping_force_n))


@njit(cache=True)
def fork_force_n(q1, u1, spring, damp_v, damp_f):
    """u_in[8] Ffork (N) from q1 (m) and u1 (m/s); spring = SpringParams.as_array()."""
    s = spring[S_MAX] - q1
    return spring_force_n(s, spring) - interp1_linext(damp_v, damp_f, u1)


def fork_sensor_mm_from_q1(q1_m, travel_m: float):
    """Front stroke sensor reading (mm from full extension, 6.6.7) for a fork extension q1."""
    return 1000.0 * (travel_m - np.asarray(q1_m))


def q1_from_fork_sensor_mm(fork_mm, travel_m: float):
    """Inverse of fork_sensor_mm_from_q1."""
    return travel_m - 1e-3 * np.asarray(fork_mm)
