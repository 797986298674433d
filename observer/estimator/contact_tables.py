"""Scheduled kinematic outputs for the 800 Hz observer: tyre slip velocities, cambers, wheel spins and
frame-A rates without the full non-linear kinematics in the loop.

The observer needs, every step, the quantities the tyre law (observer/model/tyre_law.py) forms from the
model's kinematic outputs (observer/model/kane.py KIN_NAMES) and the C-matrix gyro rows (4.11, Table
4.10). Evaluating the full kinematics costs ~40 us; the budget of the whole step is ~20 us. But every
velocity-type output is exactly linear in the generalised speeds at fixed coordinates,

    y_vel(q, u) = J(q) u          (slip velocities, wheel-centre velocities, absolute spins, omega_A,
                                   d(mu)/dt: all are partial velocities times u)

and the configuration outputs (cambers, pitch, loaded radii, contact offsets) depend on q only. So,
like the scheduled dynamics (observer/model/scheduled.py), J and the configuration outputs are
tabulated at start-up on the same roll x steer grid, with first-order Taylor terms in the suspension
and tyre coordinates dq = (q1, q2, q3, q4) - nominal, and interpolated bilinearly:

    J(q) = sum_corners w_c [J_c0 + sum_t dq_t dJ_c/dq_t],     y_cfg(q) likewise.

Columns of J are found by evaluating the kinematics at unit speeds u = e_j (exact: linear). Yaw and
position invariance as in scheduled.py: tabulated at q10 = 0 with the ground speed (u7, u8) in the
heading frame, so the caller rotates (u7, u8) into the heading frame first.

The C-matrix gyro rows are the omega_A rows of J: ``c_matrix(J[omega rows])`` of output_matrix.py.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from observer.model import kane
from observer.model.layout import N_DOF
from observer.model.scheduled import _term_coeffs, _weights

#: Velocity-type outputs (linear in u), tabulated as J rows.
LIN_NAMES: tuple[str, ...] = (
    "slip_vel_front_x", "slip_vel_front_y", "centre_vel_front_x",
    "slip_vel_rear_x", "slip_vel_rear_y", "centre_vel_rear_x",
    "spin_front_radps", "spin_rear_radps", "omega_A_x", "omega_A_y", "omega_A_z", "mu_rate_radps",
)
#: Configuration outputs (functions of q only).
CFG_NAMES: tuple[str, ...] = (
    "camber_front_rad", "camber_rear_rad", "mu_rad", "height_A_m",
    "loaded_radius_front_m", "loaded_radius_rear_m", "S_x", "S_y", "T_x", "T_y", "heading_front_rad",
)
(L_SVF_X, L_SVF_Y, L_CVF_X, L_SVR_X, L_SVR_Y, L_CVR_X, L_SPIN_F, L_SPIN_R, L_WX, L_WY, L_WZ,
 L_MU_RATE) = range(len(LIN_NAMES))
(C_CAMBER_F, C_CAMBER_R, C_MU, C_HEIGHT, C_RADIUS_F, C_RADIUS_R, C_S_X, C_S_Y, C_T_X, C_T_Y,
 C_HEADING_F) = range(len(CFG_NAMES))
N_LIN = len(LIN_NAMES)
N_CFG = len(CFG_NAMES)
N_TERMS_KIN = 5                              # value, d/dq1 .. d/dq4
DQ_STEP_KIN = np.array([1e-3, 1e-3, 1e-4, 1e-4])
_LIN_KIN = np.array([kane.KIN[n] for n in ("slip_vel_front_x", "slip_vel_front_y", "centre_vel_front_x",
                                           "slip_vel_rear_x", "slip_vel_rear_y", "centre_vel_rear_x",
                                           "spin_front_radps", "spin_rear_radps", "omega_A_x", "omega_A_y",
                                           "omega_A_z", "mu_rate_radps")])
_CFG_KIN = np.array([kane.KIN[n] for n in CFG_NAMES])


@njit(cache=True)
def _node_outputs(q, p, mass, inertia, r_aero, lin_idx, cfg_idx, J, cfg):
    """J (N_LIN x 11) and cfg (N_CFG) of the kinematics at coordinates q (unit-speed evaluations)."""
    n = 11
    K = np.empty((n, n))
    fs = np.empty(n)
    Bf = np.empty((n, 21))
    kin = np.empty(kane.N_KIN)
    u = np.zeros(n)
    kane.evaluate(q, u, p, mass, inertia, r_aero, 0.0, K, fs, Bf, kin)
    for c in range(cfg_idx.shape[0]):
        cfg[c] = kin[cfg_idx[c]]
    for j in range(n):
        u[:] = 0.0
        u[j] = 1.0
        kane.evaluate(q, u, p, mass, inertia, r_aero, 0.0, K, fs, Bf, kin)
        for r in range(lin_idx.shape[0]):
            J[r, j] = kin[lin_idx[r]]


@njit(cache=True)
def _build(roll, steer, qn, q_ref, p, mass, inertia, r_aero, lin_idx, cfg_idx, dq_step, JT, CT):
    J = np.empty((lin_idx.shape[0], 11))
    cfg = np.empty(cfg_idx.shape[0])
    Jm = np.empty_like(J)
    cm = np.empty_like(cfg)
    for i in range(roll.shape[0]):
        for j in range(steer.shape[0]):
            q = q_ref.copy()
            q[:4] = qn
            q[8] = roll[i]
            q[10] = steer[j]
            _node_outputs(q, p, mass, inertia, r_aero, lin_idx, cfg_idx, J, cfg)
            JT[i, j, 0] = J
            CT[i, j, 0] = cfg
            for t in range(4):
                qp = q.copy()
                qp[t] += dq_step[t]
                _node_outputs(qp, p, mass, inertia, r_aero, lin_idx, cfg_idx, J, cfg)
                qm = q.copy()
                qm[t] -= dq_step[t]
                _node_outputs(qm, p, mass, inertia, r_aero, lin_idx, cfg_idx, Jm, cm)
                JT[i, j, 1 + t] = (J - Jm) / (2.0 * dq_step[t])
                CT[i, j, 1 + t] = (cfg - cm) / (2.0 * dq_step[t])


class ContactTables:
    """Tables of J and the configuration outputs on the scheduled model's grid (build ~1 s)."""

    def __init__(self, params, roll_rad: np.ndarray, steer_rad: np.ndarray, q_nominal: np.ndarray):
        self.roll = np.ascontiguousarray(roll_rad, float)
        self.steer = np.ascontiguousarray(steer_rad, float)
        self.qn = np.ascontiguousarray(q_nominal, float)
        nr, ns = len(self.roll), len(self.steer)
        self.JT = np.zeros((nr, ns, N_TERMS_KIN, N_LIN, N_DOF))
        self.CT = np.zeros((nr, ns, N_TERMS_KIN, N_CFG))
        _build(self.roll, self.steer, self.qn, params.q_reference(), params.p, params.mass, params.inertia,
               params.r_aero_A, _LIN_KIN, _CFG_KIN, DQ_STEP_KIN, self.JT, self.CT)

    @classmethod
    def for_model(cls, params, model) -> "ContactTables":
        """On the grid and nominal pose of a ScheduledModel."""
        return cls(params, model.roll, model.steer, model.qn)

    def tabs(self):
        return self.roll, self.steer, self.qn, self.JT, self.CT

    def evaluate(self, q, u_heading):
        """(lin (N_LIN), cfg (N_CFG)) at q (11) and speeds u (11) with (u7, u8) in the heading frame."""
        lin = np.empty(N_LIN)
        cfg = np.empty(N_CFG)
        contact_outputs(np.asarray(q, float), np.asarray(u_heading, float), self.roll, self.steer,
                        self.qn, self.JT, self.CT, lin, cfg)
        return lin, cfg


@njit(cache=True, fastmath=True)
def contact_outputs(q, u_h, roll, steer, qn, JT, CT, lin, cfg):
    """Fill lin (N_LIN) = J(q) u_h and cfg (N_CFG) = y_cfg(q) from the tables (module docstring)."""
    i, a = _weights(roll, q[8])
    j, b = _weights(steer, q[10])
    tc = _term_coeffs(q, qn, N_TERMS_KIN)
    nl = JT.shape[3]
    nc = CT.shape[3]
    for r in range(nl):
        lin[r] = 0.0
    for c in range(nc):
        cfg[c] = 0.0
    for ci in range(2):
        for cj in range(2):
            wgt = (a if ci else 1.0 - a) * (b if cj else 1.0 - b)
            for t in range(N_TERMS_KIN):
                cw = wgt * tc[t]
                if cw == 0.0:
                    continue
                for r in range(nl):
                    s = 0.0
                    for k in range(11):
                        s += JT[i + ci, j + cj, t, r, k] * u_h[k]
                    lin[r] += cw * s
                for c in range(nc):
                    cfg[c] += cw * CT[i + ci, j + cj, t, c]
