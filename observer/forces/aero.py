"""Aerodynamic drag and lift, mechanical drag, and the wheel-inertia drag share (4.5.5, 6.7, 7.2).

Freewheel coast-down (4.5.5, eq. 4.2): a = p v^2 + q v + r with p = -932.95e-6 1/m, q = -2.91e-3 1/s,
r = -189.67e-3 m/s^2, bike and rider m = 270 kg. The thesis splits m a:

    aerodynamic drag  Fdrag = 0.5 rho CdA v^2 = -m p v^2   -> CdA = 0.4078 m^2 at rho = 1.235 kg/m^3
    mechanical drag   Fr = m q v + m r = -0.7857 v - 51.2 N (eq. 4.7), applied as wheel torques
                      Tdf = 0.1 Fr R_f,  Tdr = 0.9 Fr R_r (split 1 : 9)

Aero forces act at the centre of pressure R (geometry.aero_centre_R): u_in[7] Fdrag is the magnitude
along -heading, u_in[6] Flift = 0.5 rho ClA v^2 along the road normal (thesis 7.2 fitted Cl and the
centre of pressure to the suspension positions in the freewheel test; the values are not published).

Wheel-inertia shear (4.5.5, Figs. 4.11-4.12): while the bike decelerates, the wheels' spin inertia is
decelerated by longitudinal tyre forces F = Ks I a with Ks_f = -11.11, Ks_r = -10.02 1/m^2. These are
exactly -1/R_eff^2 (R_eff = 0.300 m front, 0.316 m rear: the loaded rolling radii), i.e. F = -I a / R^2,
the force that spins the wheel down. The Kane model has the wheel spin inertias, so it generates these
forces itself; what it lacks is the part of the real drag they imply. The measured deceleration is that
of the whole bike including the wheels' rotational inertia, (m + sum I/R^2) a = F_drag,total, so the
m a split above leaves out sum I/R^2 a (4 % of the drag). This module supplies it as a speed-dependent
drag torque on each wheel, evaluated on the coast-down curve a_cd(v) = p v^2 + q v + r::

    T_inertia,w = -Ks_w I_w R_w a_cd(v_w) = I_w a_cd(v_w) / R_w          (< 0: opposes rolling)

so that the simulated freewheel coast-down reproduces p, q, r. Evaluating it on a_cd(v) rather than on
the instantaneous acceleration keeps it a drag: it never pushes the bike when accelerating.

Speeds: aero uses the forward road speed v; the wheel drag torques use each wheel's circumferential
speed v_w = u R_eff with a smooth sign near standstill (|v_w| < v_eps), so a stopped wheel feels no
constant torque. All wheel torques are about the spin axis, + increasing u5 / u6.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from observer.config import ConfigNode
from observer.forces.tables import smooth_sign

# packed layout
RHO, CDA, CLA, FR_LIN, FR_CONST, SPLIT_F, P_CD, Q_CD, R_CD, KS_F, KS_R, I_F, I_R, RF, RR, V_EPS, \
    INERTIA_ON = range(17)
N_AERO = 17


@dataclass(frozen=True)
class AeroParams:
    rho_kgpm3: float
    cda_m2: float
    cla_m2: float
    mech_drag_lin_nspm: float         # Fr = -(lin |v| + const) sign(v)
    mech_drag_const_n: float
    front_share: float                # of Fr applied at the front wheel (0.1)
    coast_p_per_m: float
    coast_q_per_s: float
    coast_r_mps2: float
    ks_front_per_m2: float
    ks_rear_per_m2: float
    spin_inertia_front_kgm2: float
    spin_inertia_rear_kgm2: float
    rolling_radius_front_m: float
    rolling_radius_rear_m: float
    standstill_speed_mps: float
    wheel_inertia_drag: bool

    @classmethod
    def from_config(cls, node: ConfigNode, *, spin_inertia_front_kgm2: float, spin_inertia_rear_kgm2: float,
                    rolling_radius_front_m: float, rolling_radius_rear_m: float) -> "AeroParams":
        mech = node.child("mechanical_drag")
        cd = node.child("coast_down_fit")
        wi = node.child("wheel_inertia_drag")
        return cls(
            rho_kgpm3=node.number("air_density_kgpm3", gt=0.0),
            cda_m2=node.number("cda_m2", ge=0.0),
            cla_m2=node.number("cla_m2"),
            mech_drag_lin_nspm=mech.number("linear_nspm", ge=0.0),
            mech_drag_const_n=mech.number("constant_n", ge=0.0),
            front_share=mech.number("front_share", ge=0.0, le=1.0),
            coast_p_per_m=cd.number("p_per_m"), coast_q_per_s=cd.number("q_per_s"),
            coast_r_mps2=cd.number("r_mps2"),
            ks_front_per_m2=wi.number("ks_front_per_m2", le=0.0),
            ks_rear_per_m2=wi.number("ks_rear_per_m2", le=0.0),
            spin_inertia_front_kgm2=spin_inertia_front_kgm2, spin_inertia_rear_kgm2=spin_inertia_rear_kgm2,
            rolling_radius_front_m=rolling_radius_front_m, rolling_radius_rear_m=rolling_radius_rear_m,
            standstill_speed_mps=node.number("standstill_speed_mps", gt=0.0),
            wheel_inertia_drag=wi.boolean("enabled"),
        )

    def as_array(self) -> np.ndarray:
        a = np.zeros(N_AERO)
        a[RHO], a[CDA], a[CLA] = self.rho_kgpm3, self.cda_m2, self.cla_m2
        a[FR_LIN], a[FR_CONST], a[SPLIT_F] = self.mech_drag_lin_nspm, self.mech_drag_const_n, self.front_share
        a[P_CD], a[Q_CD], a[R_CD] = self.coast_p_per_m, self.coast_q_per_s, self.coast_r_mps2
        a[KS_F], a[KS_R] = self.ks_front_per_m2, self.ks_rear_per_m2
        a[I_F], a[I_R] = self.spin_inertia_front_kgm2, self.spin_inertia_rear_kgm2
        a[RF], a[RR], a[V_EPS] = self.rolling_radius_front_m, self.rolling_radius_rear_m, \
            self.standstill_speed_mps
        a[INERTIA_ON] = 1.0 if self.wheel_inertia_drag else 0.0
        return a


@njit(cache=True)
def aero_forces(speed_mps, p):
    """(Flift, Fdrag) in N at the centre of pressure for forward road speed v (m/s).
    Fdrag = 0.5 rho CdA v|v| (eq. 4.5: + opposes forward motion); Flift = 0.5 rho ClA v^2 (+ up)."""
    qdyn = 0.5 * p[RHO] * speed_mps * abs(speed_mps)
    return p[CLA] * abs(qdyn), p[CDA] * qdyn


@njit(cache=True)
def mechanical_drag_force_n(v, p):
    """Fr(v) = -(0.7857 |v| + 51.2) sign(v) (eq. 4.7), smoothed near standstill."""
    return -(p[FR_LIN] * abs(v) + p[FR_CONST]) * smooth_sign(v, p[V_EPS])


@njit(cache=True)
def wheel_drag_torques(u5, u6, p):
    """(T_front, T_rear) spin-axis drag torques (N m, + increases u5/u6): the 10/90 split of Fr at each
    wheel's circumferential speed, plus the wheel-inertia share I a_cd(v) / R when enabled."""
    vf = u5 * p[RF]
    vr = u6 * p[RR]
    tf = p[SPLIT_F] * mechanical_drag_force_n(vf, p) * p[RF]
    tr = (1.0 - p[SPLIT_F]) * mechanical_drag_force_n(vr, p) * p[RR]
    if p[INERTIA_ON] > 0.0:
        af = (p[P_CD] * vf * vf + p[Q_CD] * abs(vf) + p[R_CD]) * smooth_sign(vf, p[V_EPS])
        ar = (p[P_CD] * vr * vr + p[Q_CD] * abs(vr) + p[R_CD]) * smooth_sign(vr, p[V_EPS])
        tf += -p[KS_F] * p[I_F] * p[RF] * af
        tr += -p[KS_R] * p[I_R] * p[RR] * ar
    return tf, tr
