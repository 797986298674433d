"""A linear slip-stiffness tyre: the force law for the Meijaard benchmark, `--rigid-tyres` and quick
analysis when no MF 6.2 property file is wanted.

Per wheel, in the contact frame (ISO-W, forces on the tyre from the road; observer/model/kane.py):

    Fz = max(0, k_z q + c_z dq/dt)                   q = tyre deflection (q3 front, q4 rear), 4.3
    Fx = -C_kappa Fz v_sx / |v_x|                     v_sx: slip velocity of the wheel material point
    Fy_ss = -C_alpha Fz v_sy / |v_x| - C_gamma Fz gamma   at the contact, v_x: wheel-centre speed
    sigma dFy/dt = |v_x| (Fy_ss - Fy)                 relaxation length sigma (5.2.16); sigma = 0: Fy = Fy_ss

Stiffnesses per unit load (C_alpha/Fz etc.), gamma = camber about +x (top to the right), so camber
thrust points to the side the wheel leans to. As C -> infinity and sigma -> 0 the slip velocities vanish:
the rolling, non-slipping wheel of the Whipple model (Meijaard 2007) is the limit. No moments.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from observer.model.kane import KIN

RIGID_SLIP_STIFFNESS = 1.0e4     # per unit load: the no-slip limit used by --rigid-tyres
RIGID_VERTICAL_NPM = 1.0e9       # N/m: rigid-wheel limit (0.6 um static deflection under 600 N). The
                                 # tyre's vertical compliance shifts the Whipple eigenvalues by O(1/k_z):
                                 # Meijaard capsize at 6 m/s (-0.00407 1/s) is off by 3.6e-4 1/s at 1e7 N/m,
                                 # 3.6e-5 at 1e8, 3.6e-6 at 1e9, with the slip stiffness changing < 1e-6
V_MIN_MPS = 0.5                  # speed floor in the slip denominators (standstill is not analysed)


@dataclass
class LinearTyre:
    k_z: float
    c_z: float
    c_alpha: float
    c_gamma: float
    c_kappa: float
    sigma_m: float

    @classmethod
    def from_geometry(cls, tg, rigid: bool = False, where: str = "tyre") -> "LinearTyre":
        """``where`` names the tyre in errors, e.g. 'bike.yaml: tyres.front'."""
        lin = tg.linear
        if rigid:
            return cls(RIGID_VERTICAL_NPM, max(tg.vertical_damping_nspm, 1.0e3), RIGID_SLIP_STIFFNESS, 0.0,
                       RIGID_SLIP_STIFFNESS, 0.0)
        missing = [k for k in ("cornering_stiffness_per_rad", "camber_stiffness_per_rad",
                               "longitudinal_stiffness", "relaxation_length_m") if k not in lin]
        if missing:
            raise ValueError(f"{where}: 'linear' section lacks {', '.join(missing)} (configs/bikes/README.md)")
        return cls(tg.vertical_stiffness_npm, tg.vertical_damping_nspm, lin["cornering_stiffness_per_rad"],
                   lin["camber_stiffness_per_rad"], lin["longitudinal_stiffness"], lin["relaxation_length_m"])

    def fz(self, defl_m: float, defl_rate: float) -> float:
        return max(0.0, self.k_z * defl_m + self.c_z * defl_rate)

    def steady(self, fz, v_sx, v_sy, v_x, gamma):
        """(Fx, Fy_ss) at load fz."""
        vx = max(abs(v_x), V_MIN_MPS)
        return -self.c_kappa * fz * v_sx / vx, -self.c_alpha * fz * v_sy / vx - self.c_gamma * fz * gamma


class LinearTyreLaw:
    """Force law for the analysis tools: tyre forces of both wheels from the model's kinematic outputs,
    gravity; suspension/drive/aero forces from an optional `extra(q, u, kin) -> u_in` callable (force
    modules, issue 5). Tyre states: lateral forces (front, rear) when sigma > 0."""

    def __init__(self, params, rigid: bool = False, extra=None):
        self.params = params
        self.front = LinearTyre.from_geometry(params.front, rigid, f"{params.file}: tyres.front")
        self.rear = LinearTyre.from_geometry(params.rear, rigid, f"{params.file}: tyres.rear")
        self.extra = extra
        self.lagged = [t.sigma_m > 0 for t in (self.front, self.rear)]
        self.n_states = sum(self.lagged)

    def vertical_stiffness(self, wheel: int) -> float:
        """N/m of the front (0) or rear (1) tyre."""
        return (self.front, self.rear)[wheel].k_z

    def _wheel(self, tyre, fz, kin, side):
        return tyre.steady(fz, kin[KIN[f"slip_vel_{side}_x"]], kin[KIN[f"slip_vel_{side}_y"]],
                           kin[KIN[f"centre_vel_{side}_x"]], kin[KIN[f"camber_{side}_rad"]])

    def inputs_and_rates(self, q, u, kin, s):
        """(u_in (21), ds/dt) at state (q, u, tyre states s)."""
        u_in = np.zeros(21) if self.extra is None else np.array(self.extra(q, u, kin), float)
        ds = np.zeros(self.n_states)
        j = 0
        for tyre, side, iq, ix, lag in ((self.front, "front", 2, 0, self.lagged[0]),
                                        (self.rear, "rear", 3, 3, self.lagged[1])):
            fz = tyre.fz(q[iq], u[iq])
            fx, fy_ss = self._wheel(tyre, fz, kin, side)
            if lag:
                vx = max(abs(kin[KIN[f"centre_vel_{side}_x"]]), V_MIN_MPS)
                fy = s[j]
                ds[j] = vx / tyre.sigma_m * (fy_ss - fy)
                j += 1
            else:
                fy = fy_ss
            u_in[ix] += fx
            u_in[ix + 1] += fy
            u_in[ix + 2] += fz
        u_in[20] = self.params.gravity_mps2
        return u_in, ds

    def steady_states(self, q, u, kin):
        """Tyre states at equilibrium (Fy = Fy_ss)."""
        s = []
        for tyre, side, iq, lag in ((self.front, "front", 2, self.lagged[0]), (self.rear, "rear", 3, self.lagged[1])):
            if lag:
                s.append(self._wheel(tyre, tyre.fz(q[iq], u[iq]), kin, side)[1])
        return np.array(s)
