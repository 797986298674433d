"""The scheduled (Hammerstein) form against the full non-linear form, and its 800 Hz stability."""
import numpy as np
import pytest

from observer.model import kane
from observer.model.layout import INPUT_INDEX as I
from observer.model.scheduled import DT_800HZ, ScheduledModel, W_NAMES

TYP_U = np.array([0.038, 0.068, 0.012, 0.016, 113.75, 110.13, 29.26, 11.10, 0.314, 0.244, 0.625])  # Table 4.7
TYP_IN = np.array([296.6, 833.7, 1149.6, 1011.5, 832.5, 1526.9, 6.1, 330.9, 1225, 3.8, 670.2, 7.6, 704.5,
                   45.3, 73.8, 7.7, 78.6, 299.4, 21.8, 102.0, 9.81])                                 # Table 4.8

# Fidelity bounds over roll +-60 deg, steer +-10 deg, full fork (0-120 mm) and swing-arm (-0.12..+0.10 rad
# about the reference, ~125 mm at the axle) travel and 0-20 mm tyre deflection, at up to twice the Table
# 4.7/4.8 mean rates and inputs (measured: 1.5 %, 0.43 mrad, 0.86 mm):
# - du/dt: 3 % of the RMS |du/dt| of each coordinate: well below the uncertainty of the tyre forces that
#   drive it (the thesis tuned pDy1 by 15 %, 1.45 -> 1.671, 5.4.1), so the scheduling is not the accuracy limit;
# - frame pitch: 1 mrad (0.06 deg, 1.4 mm at the front axle over the wheelbase);
# - main-frame CoM height: 2 mm (a fifth of a typical static tyre deflection).
BOUND_UDOT_REL, BOUND_PITCH_RAD, BOUND_HEIGHT_M = 0.03, 1e-3, 2e-3


@pytest.fixture(scope="module")
def sched(moto):
    return ScheduledModel(moto)


def test_thesis_products_first():
    assert W_NAMES[:4] == ("u9^2", "u9u10", "u9u11", "u10u11")


def test_fidelity_against_nonlinear(moto, sched):
    rng = np.random.default_rng(7)
    err, mag, emu, eh = [], [], [], []
    for _ in range(250):
        q = moto.q_reference()
        q[:4] = sched.qn
        q[0] = rng.uniform(0.0, 0.12)
        q[1] = moto.q2_ref + rng.uniform(-0.12, 0.10)
        q[2], q[3] = rng.uniform(0, 0.02, 2)
        q[8], q[10] = np.radians(rng.uniform(-60, 60)), np.radians(rng.uniform(-10, 10))
        q[9], q[6], q[7] = rng.uniform(-np.pi, np.pi), rng.uniform(-50, 50), rng.uniform(-50, 50)
        u = rng.uniform(-2, 2, 11) * TYP_U
        u_in = rng.uniform(-2, 2, 21) * TYP_IN
        u_in[20] = 9.81
        x = np.empty(22)
        x[0::2], x[1::2] = u, q
        ud_n = kane.udot(q, u, u_in, moto)
        err.append(np.abs(sched.udot(x, u_in) - ud_n))
        mag.append(ud_n)
        k = kane.kinematic_outputs(q, np.zeros(11), moto)
        mu, h = sched.pitch_height(q)
        emu.append(abs(mu - k["mu_rad"]))
        eh.append(abs(h - k["height_A_m"]))
    err, rms = np.array(err), np.sqrt(np.mean(np.square(mag), axis=0))
    assert np.all(err.max(axis=0) < BOUND_UDOT_REL * rms), err.max(axis=0) / rms
    assert max(emu) < BOUND_PITCH_RAD
    assert max(eh) < BOUND_HEIGHT_M


def test_exact_at_table_nodes(moto, sched):
    """At a grid node and the nominal suspension the tables reproduce the non-linear form to rounding."""
    q = moto.q_reference()
    q[:4] = sched.qn
    q[8], q[10], q[9] = np.radians(45), np.radians(-5), 1.0
    u = TYP_U.copy()
    x = np.empty(22)
    x[0::2], x[1::2] = u, q
    ud_n = kane.udot(q, u, TYP_IN, moto)
    assert np.allclose(sched.udot(x, TYP_IN), ud_n, rtol=1e-6, atol=1e-6 * np.abs(ud_n).max())


def test_reflected_inertia_rank_one_update(moto, sched):
    """Extra inertia on the rear-wheel spin (gear-dependent drivetrain inertia) matches the non-linear
    form with K[5, 5] increased."""
    q = moto.q_reference()
    q[:4] = sched.qn
    q[8], q[10] = np.radians(30), np.radians(2.5)
    x = np.empty(22)
    x[0::2], x[1::2] = TYP_U, q
    ud_n = kane.udot(q, TYP_U, TYP_IN, moto, k66_extra=2.3)
    assert np.allclose(sched.udot(x, TYP_IN, k66_extra=2.3), ud_n, rtol=1e-6, atol=1e-6 * np.abs(ud_n).max())
    assert not np.allclose(kane.udot(q, TYP_U, TYP_IN, moto), ud_n)


def _bump_law(bp):
    """Test-only suspension and tyre verticals with bump rubbers (4.9): fork top-out rubber and a stiff,
    heavily damped fork give a pole faster than the thesis's -373 1/s."""
    def law(x):
        u, q = x[0::2], x[1::2]
        u_in = np.zeros(21)
        u_in[I["g"]] = 9.81
        f = -2.0e4 * (q[0] - bp.q1_ref) - 1.0e4 * u[0]
        if q[0] > 0.11:
            f -= 1.0e6 * (q[0] - 0.11)
        u_in[I["Ffork"]] = f
        t = -4.0e3 * (q[1] - bp.q2_ref) - 1.0e3 * u[1]
        if q[1] > bp.q2_ref + 0.08:
            t -= 2.0e5 * (q[1] - bp.q2_ref - 0.08)
        u_in[I["Tsay"]] = t
        u_in[I["Ffwz"]] = max(0.0, 1.5e5 * q[2] + 150 * u[2])
        u_in[I["Frwz"]] = max(0.0, 1.9e5 * q[3] + 200 * u[3])
        return u_in
    return law


def _jac(f, x, h=1e-7):
    J = np.empty((len(x), len(x)))
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = h * max(1.0, abs(x[j]))
        J[:, j] = (f(x + e) - f(x - e)) / (2 * e[j])
    return J


def test_stable_at_800hz_with_bump_rubbers(moto, sched):
    law = _bump_law(moto)
    q = moto.q_reference()
    q[:4] = sched.qn
    q[0], q[1] = 0.115, moto.q2_ref + 0.09          # both bump rubbers engaged
    u = np.zeros(11)
    u[6], u[4], u[5] = 20.0, 20 / 0.282, 20 / 0.297
    x = np.empty(22)
    x[0::2], x[1::2] = u, q
    inplane = [2 * r for r in range(7)] + [2 * r + 1 for r in range(4)]   # u1..u7, q1..q4
    A = _jac(lambda y: sched.derivative(y, law(y)), x)[np.ix_(inplane, inplane)]
    lam = np.linalg.eigvals(A)
    assert lam.real.min() < -373.3                    # at least as stiff as the thesis's fastest pole

    def radius(dt):
        P = _jac(lambda y: sched.step(y, law(y), dt), x)[np.ix_(inplane, inplane)]
        z = np.linalg.eigvals(P)
        z = z[np.argsort(np.abs(z - 1.0))][3:]        # drop the neutral speed modes u5, u6, u7 (z = 1)
        return np.abs(z).max()

    assert radius(DT_800HZ) < 0.999
    assert radius(1 / 200.0) > 1.0                    # the scheme's limit is real: too coarse a step fails

    # time domain: 0.5 s from the bump rubbers at 800 Hz follows a 6400 Hz reference without chatter
    def run(n_sub):
        y, out = x.copy(), []
        for _ in range(400):
            for _ in range(n_sub):
                y = sched.step(y, law(y), DT_800HZ / n_sub)
            out.append(y[1::2][:4].copy())
        return np.array(out)
    coarse, fine = run(1), run(8)
    assert np.all(np.isfinite(coarse))
    diff = np.abs(coarse - fine)
    assert diff[:, [0, 2, 3]].max() < 1e-3           # fork, tyres: within 1 mm during the bump transient
    assert diff[80:, [0, 2, 3]].max() < 1e-4         # and within 0.1 mm after 0.1 s (first-order scheme)
    assert coarse[-1, 0] < 0.11                                     # off the top-out rubber


@pytest.mark.slow
def test_cbr600rr_bump_rubber_at_800hz():
    """The thesis bike with its own force modules (observer/forces: fork bump rubber from 105 mm) and
    MF 6.2 tyres: a start deep in the fork's bump rubber at 20 m/s, stepped at 800 Hz, follows a 6400 Hz
    reference within 1 mm (measured 0.7 mm; fastest in-plane pole about -256 1/s)."""
    from pathlib import Path

    from observer.model.params import load_bike
    from observer.model.tyre_law import MF62TyreLaw

    bp = load_bike(Path(__file__).resolve().parents[2] / "configs/bikes/cbr600rr.yaml")
    sm = ScheduledModel(bp)
    law = MF62TyreLaw(bp)

    def u_in(x):
        u, q = x[0::2], x[1::2].copy()
        q[6] = q[7] = q[9] = 0.0
        ws = kane.evaluate_all(q, u, bp)
        return law.inputs_and_rates(q, u, ws.kin, law.steady_states(q, u, ws.kin))[0]

    q = bp.q_reference()
    q[:4] = sm.qn
    q[0], q[1] = 0.008, bp.q2_ref - 0.06
    u = np.zeros(11)
    u[6], u[4], u[5] = 20.0, 20 / 0.293, 20 / 0.311
    x0 = np.empty(22)
    x0[0::2], x0[1::2] = u, q

    def run(n):
        y, out = x0.copy(), []
        for _ in range(400):
            for _ in range(n):
                y = sm.step(y, u_in(y), DT_800HZ / n)
            out.append(y[1::2][:4].copy())
        return np.array(out)

    coarse, fine = run(1), run(8)
    assert np.abs(coarse - fine).max() < 1e-3
    assert coarse[-1, 0] > 0.05                      # out of the bump rubber, towards the static sag
