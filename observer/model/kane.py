"""The full non-linear 11-DOF equations of motion by Kane's method (thesis 3.4, 4.10):

    K(q) du/dt = f(q, u, u_in),     f = F_r(u_in) + F*_r|_(du/dt = 0)

assembled numerically from the generated closed-form kinematics (observer/model/generated, written by
tools/gen_eom.py). For every mass-bearing body i (A, B, C, F, D, G) with mass m_i, central inertia I_i:

    partial velocities          v_ir = dp_i/dq_r + dp_i/dmu * dmu/dq_r            (3.4)
    partial angular velocities  w_ir = W_i[:, r] + W_i[:, mu] * dmu/dq_r
    dmu/dq = -g_q / g_mu        (implicit function theorem on the front contact constraint g = 0, 4.8)
    a_i = sum_r v_ir du_r/dt + a_ci,   alpha_i = sum_r w_ir du_r/dt + alpha_ci   (convective parts incl.
          d2mu/dt2 = dmu/dq . du/dt - (z' g_yy z)/g_mu)
    generalised inertia force   F*_r = -sum_i [m_i a_i . v_ir + (I_i alpha_i + omega_i x I_i omega_i) . w_ir]
    generalised active force    F_r  = sum_k Bf[r, k] u_in[k]     (Table 4.9 inputs incl. gravity g)

so K_rs = sum_i m_i v_ir . v_is + w_ir . I_i w_is (symmetric positive definite) and
f_r = F_r + F*_r(du/dt = 0). Bf (11 x 21) is the matrix of generalised active forces per unit input:
tyre forces act at the wheel material point at the contact (S front, T rear) in the contact frame
(x = wheel heading in the road plane, y left, z road normal), the tyre moments Mx, Mz with the angular
velocity of the wheel's carrier (F front, B rear: the contact patch does not spin with the wheel), aero at R, internal joint forces and
torques (fork Ffork, swing-arm Tsay, wheel spin Tfwy/Trwy, steer Tsteer) only on their own relative
coordinate. Sign conventions: observer/model/layout.py. Wheel spins u5, u6 are relative to the carrier
(fork F, swing-arm B): what the wheel-speed sensors measure.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from observer.model.generated.kinematics_gen import (FRAME_NAMES, PARAM_NAMES, POINT_NAMES, ROT_NAMES,
                                                     constraint_g, kinematics)
from observer.model.layout import N_DOF, N_INPUT

# Body -> index into the generated POINT_NAMES / ROT_NAMES / FRAME_NAMES (kinematics_gen.py), for the
# bodies A, B, C, F, D, G (params.BODY_NAMES order): mass centre, angular velocity (C moves with F),
# carrier frame of the inertia (wheels: their carriers B and F, being axisymmetric).
_BODY_PT = np.array([POINT_NAMES.index(b) for b in "ABCFDG"])
_BODY_ROT = np.array([ROT_NAMES.index(b) for b in "ABFFDG"])
_BODY_FRAME = np.array([FRAME_NAMES.index(b) for b in "ABFFBF"])
_PT_P, _PT_D, _PT_G, _PT_S, _PT_T = (POINT_NAMES.index(n) for n in "PDGST")
_ROT_A, _ROT_B, _ROT_F, _ROT_D, _ROT_G = (ROT_NAMES.index(n) for n in "ABFDG")
_FR_A, _FR_B, _FR_F = (FRAME_NAMES.index(n) for n in "ABF")
_P_EPS = PARAM_NAMES.index("eps")
_P_H = PARAM_NAMES.index("H_x")

# Kinematic outputs (out vector of evaluate()).
KIN_NAMES = (
    "mu_rad", "mu_rate_radps", "height_A_m", "camber_front_rad", "camber_rear_rad", "kin_steer_rad",
    "wheelbase_m", "trail_m",
    "slip_vel_front_x", "slip_vel_front_y", "slip_vel_front_z",        # wheel material point at S,
    "centre_vel_front_x", "centre_vel_front_y", "centre_vel_front_z",  # front contact frame, m/s
    "slip_vel_rear_x", "slip_vel_rear_y", "slip_vel_rear_z",
    "centre_vel_rear_x", "centre_vel_rear_y", "centre_vel_rear_z",
    "S_x", "S_y", "S_z", "T_x", "T_y", "T_z",
    "heading_front_rad", "heading_rear_rad",
    "omega_A_x", "omega_A_y", "omega_A_z",                             # gyro, A axes, rad/s
    "loaded_radius_front_m", "loaded_radius_rear_m",
    "spin_front_radps", "spin_rear_radps",                             # absolute wheel spin about the axle
)
KIN = {n: i for i, n in enumerate(KIN_NAMES)}
N_KIN = len(KIN_NAMES)


@njit(cache=True)
def solve_mu(q, p, mu0):
    """Frame pitch mu from the front-contact constraint g(q, mu) = 0 by Newton (4.8.1). Returns
    (mu, res) where res = [g, dg/dy (12)] at the solution."""
    y = np.empty(12)
    y[:11] = q
    y[11] = mu0
    res = np.empty(13)
    for _ in range(30):
        constraint_g(y, p, res)
        step = res[0] / res[12]
        y[11] -= step
        if abs(step) < 1e-13:
            break
    constraint_g(y, p, res)
    return y[11], res


@njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def _dot3(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _contact_frame(axle):
    """Contact frame of a wheel with axle unit vector `axle` (in N) on a level road: x heading,
    y left in the road plane, z road normal."""
    xc = np.array([axle[1], -axle[0], 0.0])      # axle x n
    xc /= math.sqrt(xc[0] ** 2 + xc[1] ** 2)
    yc = np.array([-xc[1], xc[0], 0.0])
    return xc, yc


@njit(cache=True)
def body_kinematics(q, u, p, mu, mudot):
    """The generated closed-form kinematics at coordinates (q, mu) and speeds (u, dmu/dt).

    Returns (z, pos, jac, acc, wmat, alc, rot, gy): z = [u, dmu/dt] (12) and the arrays of
    kinematics_gen.kinematics (point positions, their Jacobians in z and convective accelerations,
    angular-velocity matrices and convective angular accelerations, frame rotations, and the
    constraint terms; shapes and meaning there). One place that sets up the call for every user."""
    y = np.empty(12)
    y[:11] = q
    y[11] = mu
    z = np.empty(12)
    z[:11] = u
    z[11] = mudot
    pos = np.empty((9, 3))
    jac = np.empty((9, 3, 12))
    acc = np.empty((9, 3))
    wmat = np.empty((5, 3, 12))
    alc = np.empty((5, 3))
    rot = np.empty((4, 3, 3))
    gy = np.empty(13)
    kinematics(y, z, p, pos, jac, acc, wmat, alc, rot, gy)
    return z, pos, jac, acc, wmat, alc, rot, gy


@njit(cache=True)
def evaluate(q, u, p, mass, inertia, r_aero, mu0, K, fstar, Bf, kin):
    """Core of the model. Fills K (11x11), fstar (11: F*_r at du/dt = 0, plus nothing else), Bf
    (11x21: generalised active force per unit input, gravity column per unit g) and kin (N_KIN).
    Returns mu. f = fstar + Bf @ u_in."""
    mu, res = solve_mu(q, p, mu0)
    gq = res[1:12]
    gmu = res[12]
    muq = -gq / gmu
    mudot = 0.0
    for r in range(11):
        mudot += muq[r] * u[r]
    z, pos, jac, acc, wmat, alc, rot, gy = body_kinematics(q, u, p, mu, mudot)
    mu_dd_c = -gy[12] / gmu

    # Partial velocities / angular velocities with the dependent pitch eliminated.
    V = np.empty((9, 3, 11))
    ac = np.empty((9, 3))
    for i in range(9):
        for a in range(3):
            for r in range(11):
                V[i, a, r] = jac[i, a, r] + jac[i, a, 11] * muq[r]
            ac[i, a] = acc[i, a] + jac[i, a, 11] * mu_dd_c
    Wp = np.empty((5, 3, 11))
    alcc = np.empty((5, 3))
    om = np.zeros((5, 3))
    for i in range(5):
        for a in range(3):
            for r in range(11):
                Wp[i, a, r] = wmat[i, a, r] + wmat[i, a, 11] * muq[r]
            alcc[i, a] = alc[i, a] + wmat[i, a, 11] * mu_dd_c
            for k in range(12):
                om[i, a] += wmat[i, a, k] * z[k]

    K[:, :] = 0.0
    fstar[:] = 0.0
    Bf[:, :] = 0.0
    for b in range(6):
        m = mass[b]
        pi = _BODY_PT[b]
        ri = _BODY_ROT[b]
        R = rot[_BODY_FRAME[b]]
        IN = R @ inertia[b] @ R.T
        Vb = V[pi]
        Wb = Wp[ri]
        w = om[ri]
        Iw = IN @ w
        tq = IN @ alcc[ri] + _cross(w, Iw)      # I alpha_c + omega x I omega
        for r in range(11):
            s_in = 0.0
            for a in range(3):
                s_in += m * ac[pi, a] * Vb[a, r] + tq[a] * Wb[a, r]
            fstar[r] -= s_in
            Bf[r, 20] -= m * Vb[2, r]            # gravity, per unit g (-z)
            for s in range(r, 11):
                k = 0.0
                for a in range(3):
                    k += m * Vb[a, r] * Vb[a, s]
                    for c in range(3):
                        k += Wb[a, r] * IN[a, c] * Wb[c, s]
                K[r, s] += k
    for r in range(11):
        for s in range(r):
            K[r, s] = K[s, r]

    # Generalised active forces per unit input (Table 4.9).
    nz = np.array([0.0, 0.0, 1.0])
    axf = rot[_FR_F][:, 1]
    axr = rot[_FR_B][:, 1]
    xf, yf = _contact_frame(axf)
    xr, yr = _contact_frame(axr)
    rS = pos[_PT_S] - pos[_PT_G]
    rT = pos[_PT_T] - pos[_PT_D]
    wG = om[_ROT_G]
    wD = om[_ROT_D]
    vS = np.empty(3)
    vT = np.empty(3)
    for a in range(3):
        vS[a] = 0.0
        vT[a] = 0.0
        for k in range(12):
            vS[a] += jac[_PT_G, a, k] * z[k]
            vT[a] += jac[_PT_D, a, k] * z[k]
    vcG = vS.copy()
    vcD = vT.copy()
    vS += _cross(wG, rS)
    vT += _cross(wD, rT)
    RA = rot[_FR_A]
    rR = RA @ r_aero
    xh = np.array([math.cos(q[9]), math.sin(q[9]), 0.0])   # heading (frame M x axis)
    for r in range(11):
        vs = V[_PT_G, :, r] + _cross(Wp[_ROT_G, :, r], rS)
        vt = V[_PT_D, :, r] + _cross(Wp[_ROT_D, :, r], rT)
        vR = V[_PT_P, :, r] + _cross(Wp[_ROT_A, :, r], rR)
        Bf[r, 0] = vs @ xf
        Bf[r, 1] = vs @ yf
        Bf[r, 2] = vs[2]
        Bf[r, 3] = vt @ xr
        Bf[r, 4] = vt @ yr
        Bf[r, 5] = vt[2]
        Bf[r, 6] = vR[2]
        Bf[r, 7] = -(vR @ xh)
        for k in range(3):
            Bf[r, 9 + k] = _dot3(Wp[_ROT_A, :, r], RA[:, k])
        # Tyre moments Mx, Mz act on the contact patch, which turns with the wheel's carrier (fork F,
        # swing-arm B), not with the wheel spin: the thesis's points S and U (4.10) have angular velocities
        # without u5/u6. On the spinning wheel, Mz would drive the spin with Mz sin(camber) and put
        # Mz Omega sin(camber) of power into the bike (kW in a 50 deg turn), which MF's camber-free trail
        # moment does not dissipate anywhere. Same as the wheel's partial angular velocity minus its spin.
        Bf[r, 13] = _dot3(Wp[_ROT_F, :, r], xf)
        Bf[r, 15] = Wp[_ROT_F, :, r][2]
        Bf[r, 16] = _dot3(Wp[_ROT_B, :, r], xr)
        Bf[r, 18] = Wp[_ROT_B, :, r][2]
    Bf[0, 8] = 1.0      # Ffork on the fork extension q1
    Bf[1, 12] = 1.0     # Tsay on the swing-arm angle q2
    Bf[4, 14] = 1.0     # Tfwy on the front wheel spin q5
    Bf[5, 17] = 1.0     # Trwy on the rear wheel spin q6
    Bf[10, 19] = 1.0    # Tsteer on the steer angle q11

    # Kinematic outputs.
    kin[0] = mu
    kin[1] = mudot
    kin[2] = pos[_BODY_PT[0], 2]                # A's mass centre
    kin[3] = math.asin(min(1.0, max(-1.0, axf[2])))
    kin[4] = math.asin(min(1.0, max(-1.0, axr[2])))
    hf = math.atan2(xf[1], xf[0])
    hr = math.atan2(xr[1], xr[0])
    dh = hf - hr
    kin[5] = math.atan2(math.sin(dh), math.cos(dh))
    dST = pos[_PT_S] - pos[_PT_T]
    kin[6] = math.sqrt(dST[0] ** 2 + dST[1] ** 2)
    # trail: steering-axis ground intersection ahead of S along the front heading
    eax = RA @ np.array([-math.sin(p[_P_EPS]), 0.0, math.cos(p[_P_EPS])])
    Hn = pos[_PT_P] + RA @ p[_P_H:_P_H + 3]
    Xg = Hn - (Hn[2] / eax[2]) * eax
    kin[7] = (Xg - pos[_PT_S]) @ xf
    kin[8], kin[9], kin[10] = vS @ xf, vS @ yf, vS[2]
    kin[11], kin[12], kin[13] = vcG @ xf, vcG @ yf, vcG[2]
    kin[14], kin[15], kin[16] = vT @ xr, vT @ yr, vT[2]
    kin[17], kin[18], kin[19] = vcD @ xr, vcD @ yr, vcD[2]
    kin[20:23] = pos[_PT_S]
    kin[23:26] = pos[_PT_T]
    kin[26] = hf
    kin[27] = hr
    kin[28:31] = RA.T @ om[_ROT_A]
    kin[31] = math.sqrt(rS @ rS)
    kin[32] = math.sqrt(rT @ rT)
    kin[33] = _dot3(wG, axf)
    kin[34] = _dot3(wD, axr)
    return mu


@njit(cache=True)
def cholesky_solve(K, f):
    """Solve K x = f for symmetric positive definite K (Cholesky; the thesis's C version, 4.10).
    Raises if K is not positive definite."""
    n = K.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = K[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if s <= 0.0:
            raise ValueError("mass matrix not positive definite")
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            t = K[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / L[j, j]
    x = f.copy()
    for i in range(n):
        t = x[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]
    return x


@njit(cache=True)
def udot_nonlinear(q, u, u_in, p, mass, inertia, r_aero, mu0, k66_extra=0.0):
    """du/dt = K^-1 f of the full non-linear model (numba, for the truth plant). Returns (udot, mu).
    k66_extra: inertia added to the rear-wheel spin entry K[5, 5] (kg m^2), e.g. the crank and gearbox
    inertia reflected through the engaged gear (observer/forces: BikeForces.rear_reflected_inertia_kgm2)."""
    K = np.empty((11, 11))
    fs = np.empty(11)
    Bf = np.empty((11, 21))
    kin = np.empty(N_KIN)
    mu = evaluate(q, u, p, mass, inertia, r_aero, mu0, K, fs, Bf, kin)
    K[5, 5] += k66_extra
    return cholesky_solve(K, fs + Bf @ u_in), mu


@njit(cache=True)
def solve_udot(K, fstar, Bf, u_in, k66_extra=0.0):
    """du/dt from one evaluate() result and the inputs: the truth plant's sequence is
    evaluate(...) -> kin (slips, cambers) -> tyre and force models -> u_in -> solve_udot."""
    Kc = K.copy()
    Kc[5, 5] += k66_extra
    return cholesky_solve(Kc, fstar + Bf @ u_in)


class Workspace:
    """Preallocated arrays for repeated evaluation from Python."""

    def __init__(self):
        self.K = np.empty((N_DOF, N_DOF))
        self.fstar = np.empty(N_DOF)
        self.Bf = np.empty((N_DOF, N_INPUT))
        self.kin = np.empty(N_KIN)
        self.mu = 0.0


def _args(params):
    return params.p, params.mass, params.inertia, params.r_aero_A


def evaluate_all(q, u, params, ws: Workspace | None = None) -> Workspace:
    """Evaluate K, F*_r(du/dt=0), Bf and the kinematic outputs into a Workspace (warm-started mu)."""
    ws = ws or Workspace()
    p, m, I, ra = _args(params)
    ws.mu = evaluate(np.asarray(q, float), np.asarray(u, float), p, m, I, ra, ws.mu, ws.K, ws.fstar,
                     ws.Bf, ws.kin)
    return ws


def mass_matrix_and_forcing(q, u, u_in, params, k66_extra=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(K, f) with K du/dt = f. q, u: (11,) SI (layout.py); u_in: (21,) Table 4.9 (incl. g);
    k66_extra: reflected drivetrain inertia on the rear-wheel spin (kg m^2)."""
    ws = evaluate_all(q, u, params)
    K = ws.K.copy()
    K[5, 5] += k66_extra
    return K, ws.fstar + ws.Bf @ np.asarray(u_in, float)


def udot(q, u, u_in, params, k66_extra=0.0) -> np.ndarray:
    """du/dt of the full non-linear model (Cholesky solve)."""
    p, m, I, ra = _args(params)
    return udot_nonlinear(np.asarray(q, float), np.asarray(u, float), np.asarray(u_in, float), p, m, I, ra,
                          0.0, k66_extra)[0]


def kinematic_outputs(q, u, params) -> dict[str, float]:
    """Named kinematic outputs (KIN_NAMES) at (q, u): pitch, height, cambers, kinematic steer,
    wheelbase, trail, contact-point and wheel-centre velocities in the contact frames, gyro rates."""
    ws = evaluate_all(q, u, params)
    return {n: float(v) for n, v in zip(KIN_NAMES, ws.kin)}


@njit(cache=True)
def imu_kinematics_nb(q, u, udot_, p, r_imu, g):
    """(acceleration, specific force, angular velocity) of the point r_imu of A (rel. to P, A axes),
    all in A axes: a = a_P + alpha x r + omega x (omega x r), specific force = a - g_vec."""
    mu, res = solve_mu(q, p, 0.0)
    muq = -res[1:12] / res[12]
    z, pos, jac, acc, wmat, alc, rot, gy = body_kinematics(q, u, p, mu, muq @ u)
    mudd = muq @ udot_ - gy[12] / res[12]
    zd = np.empty(12)
    zd[:11] = udot_
    zd[11] = mudd
    aP = jac[_PT_P] @ zd + acc[_PT_P]
    w = wmat[_ROT_A] @ z
    al = wmat[_ROT_A] @ zd + alc[_ROT_A]
    RA = rot[_FR_A]
    r = RA @ r_imu
    a = aP + _cross(al, r) + _cross(w, _cross(w, r))
    grav = np.array([0.0, 0.0, -g])
    return RA.T @ a, RA.T @ (a - grav), RA.T @ w


def trail_points(kin, trail_front_m: float, trail_rear_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Pneumatic trail points U (front) and V (rear) of Table 4.1: the contact points moved back along
    the wheel heading by the tyre's pneumatic trail (MF 6.2 output t). The model applies the tyre forces
    at S and T with MF's aligning moment Mz, which already contains the trail, so U and V are outputs."""
    out = []
    for side, t in (("front", trail_front_m), ("rear", trail_rear_m)):
        h = kin[KIN[f"heading_{side}_rad"]]
        c = np.array([kin[KIN[f"{'S' if side == 'front' else 'T'}_{a}"]] for a in "xyz"])
        out.append(c - t * np.array([math.cos(h), math.sin(h), 0.0]))
    return out[0], out[1]


def imu_kinematics(q, u, udot_, params, g=None):
    """IMU point on A: (acceleration, specific force (what an accelerometer reads), angular velocity),
    all in A's ISO axes, SI. udot_ from the model (du/dt)."""
    g = params.gravity_mps2 if g is None else g
    return imu_kinematics_nb(np.asarray(q, float), np.asarray(u, float), np.asarray(udot_, float), params.p,
                             params.r_imu_A, g)
