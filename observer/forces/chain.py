"""Drive-chain tension torques on the swing-arm and main frame (4.5.2, Fig. 4.10).

With positive drive torque only the upper chain run is in tension; with negative (engine braking) only
the lower run. The tension F = |T_rw| / r_rear acts along the tensioned run: on the rear sprocket
(swing-arm side) towards the gearbox sprocket, and equal and opposite on the gearbox sprocket (main
frame). The tangent points are fixed in the frame and swing-arm for a given q2, so "the chain force acts
as though it were applied to the frame and swing-arm at those points": an equal and opposite pair of
torques about the swing-arm pivot P,

    M = (t_rear - P) x (F e),        e = unit vector from the rear tangent point to the front one,

on the swing-arm and (-M) on the main frame. Generalised on q2 (B = A Ry(-q2), so +q2 is rotation about
-y): ``T_chain = -M_y``. It is returned as part of u_in[12] Tsay (internal B on A: the model applies the
reaction to A), so no separate main-frame entry is needed.

Consistency with the wheel torque: u_in[17] Trwy (drive) acts on the rear wheel with its reaction on the
swing-arm; the chain pair above is the full moment of the chain force about P, so swing-arm plus wheel
receive exactly the chain force's moment (F r_rear about the axle to the wheel, the rest to the arm).

Geometry (A axes, [x, z] relative to P): gearbox sprocket centre C fixed in A; rear sprocket centre at
the rear axle, at distance L_sa from P along the swing-arm line (angle q2 below A's x axis). Pitch
radii r = p / (2 sin(pi / N)) from the tooth counts of Table 6.1 and the chain pitch. The run lines are
the external tangents of the two pitch circles: unit normal n with n.(A - C) = r_front - r_rear, upper
run n_z > 0, lower run n_z < 0; tangent points C + r_front n and A + r_rear n.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from observer.config import ConfigNode


def pitch_radius_m(teeth: int, pitch_m: float) -> float:
    """Sprocket pitch-circle radius (m)."""
    return pitch_m / (2.0 * math.sin(math.pi / teeth))


@dataclass(frozen=True)
class ChainParams:
    sprocket_centre_C: np.ndarray     # [x, z] relative to the pivot P, A axes
    swingarm_length_m: float
    r_front_m: float
    r_rear_m: float

    @classmethod
    def from_config(cls, node: ConfigNode, *, front_teeth: int, rear_teeth: int,
                    swingarm_length_m: float) -> "ChainParams":
        pitch = node.number("pitch_m", gt=0.0)
        c = node.array("gearbox_sprocket_centre_from_pivot", shape=(2,))
        if np.hypot(c[0], c[1]) > 0.5:
            raise node.error("gearbox_sprocket_centre_from_pivot", "a point within 0.5 m of the pivot",
                             c.tolist())
        return cls(np.asarray(c, float), swingarm_length_m, pitch_radius_m(front_teeth, pitch),
                   pitch_radius_m(rear_teeth, pitch))

    def as_array(self) -> np.ndarray:
        return np.array([self.sprocket_centre_C[0], self.sprocket_centre_C[1], self.swingarm_length_m,
                         self.r_front_m, self.r_rear_m])

    def torque_nm(self, q2_rad: float, rear_wheel_torque_nm: float) -> float:
        return float(chain_swingarm_torque_nm(q2_rad, rear_wheel_torque_nm, self.as_array()))

    def run_arm_m(self, q2_rad: float, upper: bool) -> float:
        """Perpendicular distance from P to the upper/lower run (signed: + = run above P)."""
        return float(_run_arm(q2_rad, 1.0 if upper else -1.0, self.as_array()))


@njit(cache=True)
def _tangent_geometry(q2, upper, p):
    """(rear tangent point x, z, run direction ex, ez) for the upper (upper > 0) or lower run."""
    cx, cz, L, r1, r2 = p[0], p[1], p[2], p[3], p[4]
    ax, az = -L * math.cos(q2), -L * math.sin(q2)          # rear axle relative to P
    dx, dz = ax - cx, az - cz
    D = math.sqrt(dx * dx + dz * dz)
    phi = math.atan2(dz, dx)
    psi = math.acos((r1 - r2) / D)
    n1x, n1z = math.cos(phi + psi), math.sin(phi + psi)
    n2x, n2z = math.cos(phi - psi), math.sin(phi - psi)
    if (n1z > n2z) == (upper > 0):
        nx, nz = n1x, n1z
    else:
        nx, nz = n2x, n2z
    trx, trz = ax + r2 * nx, az + r2 * nz
    tfx, tfz = cx + r1 * nx, cz + r1 * nz
    ex, ez = tfx - trx, tfz - trz
    le = math.sqrt(ex * ex + ez * ez)
    return trx, trz, ex / le, ez / le


@njit(cache=True)
def _run_arm(q2, upper, p):
    trx, trz, ex, ez = _tangent_geometry(q2, upper, p)
    # signed distance of P (origin) from the run line, + when the line passes above P
    return trz * ex - trx * ez


@njit(cache=True)
def chain_swingarm_torque_nm(q2, rear_wheel_torque, p):
    """Chain part of u_in[12] Tsay (N m, + increases q2) for a drive torque at the rear wheel (N m,
    + = driving). p = ChainParams.as_array()."""
    if rear_wheel_torque == 0.0:
        return 0.0
    upper = 1.0 if rear_wheel_torque > 0.0 else -1.0
    F = abs(rear_wheel_torque) / p[4]
    trx, trz, ex, ez = _tangent_geometry(q2, upper, p)
    # M_y = r_z F_x - r_x F_z with r = tangent point - P, F = F e
    My = trz * F * ex - trx * F * ez
    return -My
