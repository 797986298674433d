"""The scheduled (Hammerstein) form of the 11-DOF model, stepped at a fixed 800 Hz (thesis 4.8-4.10):

    dx/dt = A x + B(s, dq) u_in + R(s, dq) w,     x = [u1, q1, ..., u11, q11]  (layout.py)

* A: the kinematic rows dq_r/dt = u_r (the model's own forces all enter through u_in, gravity included
  as u_in[20] = g, so no other state-linear term remains; force laws close the loop outside).
* B = K^-1 Bf and R = K^-1 Gamma are the kinematic coefficients (4.37), tabulated at start-up from the
  full non-linear form (observer/model/kane.py) on a grid of roll q9 (+-60 deg) and steer q11 (+-10 deg),
  interpolated bilinearly, and expanded in the suspension and tyre coordinates dq = (q1, q2, q3, q4) -
  nominal about the static pose (the thesis's Taylor coefficients, 4.8.1): first order in all four, plus
  the second-order terms dq1^2, dq2^2 and dq1 dq2 of the long-travel fork and swing-arm (N_TERMS).
* w: products of speeds. The thesis kept [u9^2, u9 u10, u9 u11, u10 u11] (4.34-4.37); they are the first
  four entries of W_PAIRS. Measured on a sport-bike parameter set at the Table 4.7 mean rates, the
  wheel-spin gyroscopic products dominate (u5 u9 ~27, u5 u10 ~8, u5 u11 ~1.6, u6 u9 ~0.8 rad/s^2 in
  du/dt, versus 0.06 for u9^2), so all 45 products of (u1..u6, u9, u10, u11) are kept: the convective
  inertia forces are exactly quadratic in u at fixed q, so w is then exact and the only approximation is
  the scheduling of the coefficients. The thesis instead moved the wheel gyroscopic torques into u_in.
* Yaw and position invariance: the coefficients are tabulated at q7 = q8 = q10 = 0 with the ground speed
  (u7, u8) in the heading frame; the step rotates (u7, u8) into the heading frame and the accelerations
  back, which is exact. Wheel angles q5, q6 do not enter.

Outputs: frame pitch mu and main-frame CoM height from the same tables (the H and K coefficients of
Table 4.6), with the same Taylor terms in dq, scheduled on (roll, steer).

Integration (800 Hz, u_in held over the step): semi-implicit (symplectic) Euler,
    u_{n+1} = u_n + h (B u_in + R w)(x_n),   q_{n+1} = q_n + h u_{n+1}.
For a force law closing the loop with stiffness k and damping c on a mode of mass m this is stable
while (w h)^2 + 2 (c/m) h < 4 (w^2 = k/m), i.e. for real poles down to about -2/h = -1600 1/s and
undamped oscillation up to 2/h rad/s; the thesis's fastest pole (-373.3 1/s, bump rubbers, 4.9) gives
(c/m) h ~ 0.47. tests/model/test_scheduled.py runs the bump-rubber case at 800 Hz.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from observer.model import kane
from observer.model.layout import N_DOF, N_INPUT, INPUT_INDEX

SPEED_IDX = (0, 1, 2, 3, 4, 5, 8, 9, 10)         # u1..u6, u9, u10, u11 (0-based)
_THESIS = [(8, 8), (8, 9), (8, 10), (9, 10)]     # u9^2, u9 u10, u9 u11, u10 u11
W_PAIRS = tuple(_THESIS + [(j, k) for a, j in enumerate(SPEED_IDX) for k in SPEED_IDX[a:]
                           if (j, k) not in _THESIS])
N_WFULL = len(W_PAIRS)
W_NAMES = tuple(f"u{j + 1}u{k + 1}" if j != k else f"u{j + 1}^2" for j, k in W_PAIRS)
_PAIRS = np.array(W_PAIRS, dtype=np.int64)
ROLL_GRID_DEG = np.arange(-60.0, 60.01, 5.0)
STEER_GRID_DEG = np.arange(-10.0, 10.01, 2.5)
DQ_STEP = np.array([1e-3, 1e-3, 1e-4, 1e-4])     # central-difference steps for q1..q4 (m, rad, m, m)
DQ_STEP2 = np.array([1e-2, 1e-2])                # steps for the second derivatives in q1, q2
N_TERMS = 8                                      # value, 4 first-order, 3 second-order (q1, q2) terms
DT_800HZ = 1.0 / 800.0


def static_pose(params) -> np.ndarray:
    """Nominal q1..q4 for the Taylor expansion: the reference suspension and the static tyre deflections
    (static wheel loads from the rigid-body balance of the non-linear model, divided by the tyre
    vertical stiffnesses)."""
    q = params.q_reference()
    ws = kane.evaluate_all(q, np.zeros(N_DOF), params)
    cols = [INPUT_INDEX["Ffwz"], INPUT_INDEX["Frwz"], INPUT_INDEX["Ffork"], INPUT_INDEX["Tsay"]]
    x, *_ = np.linalg.lstsq(ws.Bf[:, cols], -ws.Bf[:, 20] * params.gravity_mps2, rcond=None)
    q[2] = max(0.0, x[0]) / params.front.vertical_stiffness_npm
    q[3] = max(0.0, x[1]) / params.rear.vertical_stiffness_npm
    return q[:4].copy()


@njit(cache=True)
def gamma_matrix(q, p, mass, inertia, r_aero, pairs):
    """Gamma (11 x n_pairs): F*_r(du/dt = 0) = sum_p Gamma[:, p] u_j u_k, (j, k) = pairs[p]; exact,
    since the convective inertia forces are quadratic in u at fixed q (polarisation identity)."""
    n = 11
    K = np.empty((n, n))
    fs = np.empty(n)
    Bf = np.empty((n, 21))
    kin = np.empty(kane.N_KIN)
    diag = np.zeros((n, n))
    u = np.zeros(n)
    for j in range(n):
        u[:] = 0.0
        u[j] = 1.0
        kane.evaluate(q, u, p, mass, inertia, r_aero, 0.0, K, fs, Bf, kin)
        diag[:, j] = fs
    G = np.empty((n, pairs.shape[0]))
    for m in range(pairs.shape[0]):
        j, k = pairs[m, 0], pairs[m, 1]
        if j == k:
            G[:, m] = diag[:, j]
        else:
            u[:] = 0.0
            u[j] = 1.0
            u[k] = 1.0
            kane.evaluate(q, u, p, mass, inertia, r_aero, 0.0, K, fs, Bf, kin)
            G[:, m] = fs - diag[:, j] - diag[:, k]
    return G


def _node(q, params, ws):
    """B' = K^-1 Bf (11 x 21), R' = K^-1 Gamma (11 x N_WFULL), [mu, height]."""
    G = gamma_matrix(q, params.p, params.mass, params.inertia, params.r_aero_A, _PAIRS)
    kane.evaluate_all(q, np.zeros(N_DOF), params, ws)
    L = np.linalg.cholesky(ws.K)
    solve = lambda M: np.linalg.solve(L.T, np.linalg.solve(L, M))
    e6 = np.zeros((N_DOF, 1))
    e6[5] = 1.0
    return (np.hstack([solve(ws.Bf), solve(e6)]), solve(G),
            np.array([ws.kin[kane.KIN["mu_rad"]], ws.kin[kane.KIN["height_A_m"]]]))


class ScheduledModel:
    """Tables of the scheduled form for one bike (build once at start-up, ~seconds)."""

    def __init__(self, params, roll_grid_deg=ROLL_GRID_DEG, steer_grid_deg=STEER_GRID_DEG, q_nominal=None):
        self.params = params
        self.roll = np.radians(np.asarray(roll_grid_deg, float))
        self.steer = np.radians(np.asarray(steer_grid_deg, float))
        self.qn = static_pose(params) if q_nominal is None else np.asarray(q_nominal, float)
        nr, ns = len(self.roll), len(self.steer)
        nt = N_TERMS
        # [roll, steer, term, row, col]; terms: value, d/dq1..q4, d2/dq1^2, d2/dq2^2, d2/dq1dq2
        # last column: column 6 of K^-1 (rank-one update for reflected drivetrain inertia)
        self.Mt = np.zeros((nr, ns, nt, N_DOF, N_INPUT + N_WFULL + 1))
        self.Kt = np.zeros((nr, ns, nt, 2))
        ws = kane.Workspace()
        for i, phi in enumerate(self.roll):
            for j, dl in enumerate(self.steer):
                q = params.q_reference()
                q[:4] = self.qn
                q[8], q[10] = phi, dl

                def node(dq):
                    qq = q.copy()
                    qq[:4] += dq
                    b, r, k = _node(qq, params, ws)
                    return np.hstack([b[:, :N_INPUT], r, b[:, N_INPUT:]]), k

                m0, k0 = node(np.zeros(4))
                self.Mt[i, j, 0], self.Kt[i, j, 0] = m0, k0
                for t in range(4):
                    e = np.zeros(4)
                    e[t] = DQ_STEP[t]
                    (mp, kp), (mm, km) = node(e), node(-e)
                    self.Mt[i, j, 1 + t] = (mp - mm) / (2 * DQ_STEP[t])
                    self.Kt[i, j, 1 + t] = (kp - km) / (2 * DQ_STEP[t])
                for t in range(2):                       # second order in q1, q2 (fork, swing-arm)
                    h2 = DQ_STEP2[t] ** 2
                    e = np.zeros(4)
                    e[t] = DQ_STEP2[t]
                    (mp, kp), (mm, km) = node(e), node(-e)
                    self.Mt[i, j, 5 + t] = (mp - 2 * m0 + mm) / h2
                    self.Kt[i, j, 5 + t] = (kp - 2 * k0 + km) / h2
                h = DQ_STEP2
                mpp, kpp = node(np.array([h[0], h[1], 0, 0]))
                mpm, kpm = node(np.array([h[0], -h[1], 0, 0]))
                mmp, kmp = node(np.array([-h[0], h[1], 0, 0]))
                mmm, kmm = node(np.array([-h[0], -h[1], 0, 0]))
                self.Mt[i, j, 7] = (mpp - mpm - mmp + mmm) / (4 * h[0] * h[1])
                self.Kt[i, j, 7] = (kpp - kpm - kmp + kmm) / (4 * h[0] * h[1])
        self.pairs = np.array(W_PAIRS, dtype=np.int64)

    # -- fast paths ------------------------------------------------------------------------------
    def _tabs(self):
        return self.roll, self.steer, self.qn, self.Mt, self.pairs

    def udot(self, x, u_in, k66_extra=0.0) -> np.ndarray:
        """du/dt (11) of the scheduled form at interleaved state x (22) and inputs u_in (21);
        k66_extra: drivetrain inertia reflected to the rear-wheel spin (kg m^2)."""
        return sched_udot(np.asarray(x, float), np.asarray(u_in, float), *self._tabs(), k66_extra)

    def derivative(self, x, u_in, k66_extra=0.0) -> np.ndarray:
        """dx/dt = A x + B u_in + R w (22, interleaved)."""
        x = np.asarray(x, float)
        ud = self.udot(x, u_in, k66_extra)
        dx = np.empty(2 * N_DOF)
        dx[0::2] = ud
        dx[1::2] = x[0::2]
        return dx

    def step(self, x, u_in, dt=DT_800HZ, k66_extra=0.0) -> np.ndarray:
        """One semi-implicit Euler step (module docstring); returns the new interleaved state."""
        x = np.array(x, float)
        sched_step(x, np.asarray(u_in, float), dt, *self._tabs(), k66_extra)
        return x

    def pitch_height(self, q) -> tuple[float, float]:
        """(mu, main-frame CoM height) from the tables at coordinates q (11)."""
        q = np.asarray(q, float)
        v = sched_kin(q, self.roll, self.steer, self.qn, self.Kt)
        return float(v[0]), float(v[1])

    def matrices(self, x):
        """(A, B, R) at state x in the interleaved layout: A (22x22), B (22x21), R (22xN_WFULL), heading
        frame (u7, u8 along / across the heading). For the observer's linear predictions."""
        x = np.asarray(x, float)
        q = x[1::2]
        M = sched_coeffs(q, self.roll, self.steer, self.qn, self.Mt)
        B1, R1 = M[:, :N_INPUT], M[:, N_INPUT:N_INPUT + N_WFULL]
        A = np.zeros((2 * N_DOF, 2 * N_DOF))
        for r in range(N_DOF):
            A[2 * r + 1, 2 * r] = 1.0
        B = np.zeros((2 * N_DOF, N_INPUT))
        R = np.zeros((2 * N_DOF, N_WFULL))
        B[0::2] = B1
        R[0::2] = R1
        return A, B, R


@njit(cache=True)
def _weights(grid, v):
    n = grid.shape[0]
    if v <= grid[0]:
        return 0, 0.0
    if v >= grid[n - 1]:
        return n - 2, 1.0
    i = int((v - grid[0]) / (grid[1] - grid[0]))
    if i > n - 2:
        i = n - 2
    return i, (v - grid[i]) / (grid[i + 1] - grid[i])


@njit(cache=True)
def sched_coeffs(q, roll, steer, qn, Mt):
    """Interpolated [B' | R'] (11 x (21 + N_WFULL)) at coordinates q."""
    i, a = _weights(roll, q[8])
    j, b = _weights(steer, q[10])
    nt = Mt.shape[2]
    tc = _term_coeffs(q, qn, nt)
    M = np.zeros((Mt.shape[3], Mt.shape[4]))
    for ci in range(2):
        for cj in range(2):
            wgt = (a if ci else 1.0 - a) * (b if cj else 1.0 - b)
            for t in range(nt):
                M += (wgt * tc[t]) * Mt[i + ci, j + cj, t]
    return M


@njit(cache=True)
def sched_kin(q, roll, steer, qn, Kt):
    i, a = _weights(roll, q[8])
    j, b = _weights(steer, q[10])
    nt = Kt.shape[2]
    tc = _term_coeffs(q, qn, nt)
    out = np.zeros(2)
    for ci in range(2):
        for cj in range(2):
            wgt = (a if ci else 1.0 - a) * (b if cj else 1.0 - b)
            for t in range(nt):
                for m in range(2):
                    out[m] += wgt * tc[t] * Kt[i + ci, j + cj, t, m]
    return out


@njit(cache=True, fastmath=True)
def sched_udot(x, u_in, roll, steer, qn, Mt, pairs, k66_extra):
    """du/dt of the scheduled form (module docstring), interleaved state x (22). Mt = [B' | R'] tables
    (roll, steer, term, 11, 21 + N_WFULL + 1); terms = value, then first- and second-order dq terms; the
    last column is K^-1 e6, for the rank-one (Sherman-Morrison) update by k66_extra, inertia added to
    K[5, 5] (drivetrain reflected to the rear wheel): du/dt -= a k6 (du6/dt) / (1 + a k6[5])."""
    n = 11
    nin = u_in.shape[0]
    nw = pairs.shape[0]
    nv = nin + nw
    u = np.empty(n)
    q = np.empty(n)
    for r in range(n):
        u[r] = x[2 * r]
        q[r] = x[2 * r + 1]
    c10, s10 = math.cos(q[9]), math.sin(q[9])
    v = np.empty(nv)
    for k in range(nin):
        v[k] = u_in[k]
    for p in range(nw):
        v[nin + p] = u[pairs[p, 0]] * u[pairs[p, 1]]
    i, a = _weights(roll, q[8])
    j, b = _weights(steer, q[10])
    nt = Mt.shape[2]
    tc = _term_coeffs(q, qn, nt)
    ud = np.zeros(n)
    k6 = np.zeros(n)
    for ci in range(2):
        for cj in range(2):
            wgt = (a if ci else 1.0 - a) * (b if cj else 1.0 - b)
            for t in range(nt):
                c = wgt * tc[t]
                for r in range(n):
                    s = 0.0
                    for k in range(nv):
                        s += Mt[i + ci, j + cj, t, r, k] * v[k]
                    ud[r] += c * s
                    k6[r] += c * Mt[i + ci, j + cj, t, r, nv]
    if k66_extra != 0.0:
        fac = k66_extra * ud[5] / (1.0 + k66_extra * k6[5])
        for r in range(n):
            ud[r] -= fac * k6[r]
    # heading-frame accelerations of T back to N
    a7, a8 = ud[6], ud[7]
    ud[6] = c10 * a7 - s10 * a8
    ud[7] = s10 * a7 + c10 * a8
    return ud


@njit(cache=True)
def _term_coeffs(q, qn, nt):
    """Multipliers of the Taylor terms: 1, dq1..dq4, then (if present) dq1^2/2, dq2^2/2, dq1 dq2."""
    tc = np.empty(nt)
    tc[0] = 1.0
    for t in range(4):
        tc[1 + t] = q[t] - qn[t]
    if nt > 5:
        tc[5] = 0.5 * tc[1] * tc[1]
        tc[6] = 0.5 * tc[2] * tc[2]
        tc[7] = tc[1] * tc[2]
    return tc


@njit(cache=True)
def sched_step(x, u_in, dt, roll, steer, qn, Mt, pairs, k66_extra):
    """Semi-implicit Euler step in place: u += dt du/dt(x_n); q += dt u_new."""
    ud = sched_udot(x, u_in, roll, steer, qn, Mt, pairs, k66_extra)
    for r in range(11):
        x[2 * r] += dt * ud[r]
        x[2 * r + 1] += dt * x[2 * r]


def run_bench() -> dict[str, float]:
    """model_step_us: one scheduled 800 Hz step (tyre forces excluded); model_nonlinear_kf_us: the full
    non-linear K, f evaluation; model_nonlinear_udot_us: K, f and the Cholesky solve."""
    from pathlib import Path

    from observer.bench import time_call
    from observer.model.params import load_bike

    root = Path(__file__).resolve().parents[2]
    path = root / "configs/bikes/cbr600rr.yaml"
    if not path.exists():
        path = root / "tests/model/moto_fixture.yaml"
    bp = load_bike(path)
    sm = ScheduledModel(bp)
    x = np.zeros(2 * N_DOF)
    q = bp.q_reference()
    q[:4] = sm.qn
    q[8], q[10] = 0.5, 0.02
    u = np.array([0.04, 0.07, 0.01, 0.02, 110.0, 105.0, 29.0, 11.0, 0.3, 0.24, 0.6])
    x[1::2], x[0::2] = q, u
    u_in = np.array([296.6, 833.7, 1149.6, 1011.5, 832.5, 1526.9, 6.1, 330.9, 1225, 3.8, 670.2, 7.6, 704.5,
                     45.3, 73.8, 7.7, 78.6, 299.4, 21.8, 102.0, 9.81])      # Table 4.8 magnitudes
    tabs = sm._tabs()
    xs = x.copy()

    def step():
        sched_step(xs, u_in, DT_800HZ, *tabs, 0.0)
        xs[:] = x

    K = np.empty((11, 11)); fs = np.empty(11); Bf = np.empty((11, 21)); kin = np.empty(kane.N_KIN)
    p, m, I, ra = bp.p, bp.mass, bp.inertia, bp.r_aero_A
    kf = lambda: kane.evaluate(q, u, p, m, I, ra, 0.0, K, fs, Bf, kin)
    ud = lambda: kane.udot_nonlinear(q, u, u_in, p, m, I, ra, 0.0)
    return {"model_step_us": time_call(step) * 1e6, "model_nonlinear_kf_us": time_call(kf) * 1e6,
            "model_nonlinear_udot_us": time_call(ud) * 1e6}
