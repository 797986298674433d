"""Non-linear 11-DOF model: mass matrix, Kane's equations against Lagrange, free fall, statics,
energy, kinematic outputs."""
import itertools
import math

import numpy as np
import pytest

from observer.model import kane
from observer.model.layout import INPUT_INDEX as I

G = 9.81


def _grid(bp):
    """Operating range (4.8): roll +-60 deg, steer +-10 deg, fork and swing-arm travel, tyre deflection."""
    for roll, steer, dq1, dq2, q3, q4 in itertools.product(
            np.radians([-60, -30, 0, 45, 60]), np.radians([-10, 0, 10]), (-0.08, 0.0, 0.03),
            (-0.12, 0.0, 0.1), (0.0, 0.02), (0.0, 0.02)):
        q = bp.q_reference()
        q[0] = max(0.0, q[0] + dq1)
        q[1] += dq2
        q[2], q[3], q[8], q[10] = q3, q4, roll, steer
        q[9] = 0.7
        yield q


@pytest.mark.parametrize("bike", ["moto", "meijaard"])
def test_mass_matrix_symmetric_positive_definite(bike, request):
    bp = request.getfixturevalue(bike)
    rng = np.random.default_rng(1)
    free = [r - 1 for r in range(1, 12) if r not in bp.locked]
    n = 0
    for q in _grid(bp):
        K, _ = kane.mass_matrix_and_forcing(q, rng.normal(size=11), np.zeros(21), bp)
        assert np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
        Kf = K[np.ix_(free, free)]
        assert np.linalg.eigvalsh(Kf).min() > 1e-6 * np.abs(Kf).max()
        n += 1
    assert n == 5 * 3 * 3 * 3 * 2 * 2


@pytest.fixture(scope="module")
def cbr():
    from pathlib import Path

    from observer.model.params import load_bike
    return load_bike(Path(__file__).resolve().parents[2] / "configs/bikes/cbr600rr.yaml")


@pytest.mark.parametrize("bike", ["moto", "cbr"])
def test_kane_inertia_forces_match_lagrange(bike, request):
    """For u = dq/dt (holonomic), F*_r(du/dt=0) = -(dK/dt u - 1/2 d(u'Ku)/dq_r): checks the convective
    terms, the dependent pitch and its second derivatives (torus crowns; the .tir profile for cbr)."""
    moto = request.getfixturevalue(bike)
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = moto.q_reference() + np.r_[0.02, 0.05, 0.01, 0.01, 0, 0, 1.0, -2.0, 0.6, 0.4, 0.1] * rng.uniform(-1, 1, 11)
        u = rng.normal(size=11) * np.r_[0.3, 1, 0.1, 0.1, 50, 50, 20, 5, 1, 1, 2]
        fstar = kane.evaluate_all(q, u, moto).fstar.copy()
        h = 1e-6
        dK = np.array([(kane.evaluate_all(q + h * e, np.zeros(11), moto).K - kane.evaluate_all(q - h * e, np.zeros(11), moto).K)
                       / (2 * h) for e in np.eye(11)])
        lag = -(np.einsum("kij,k,j->i", dK, u, u) - 0.5 * np.einsum("rij,i,j->r", dK, u, u))
        assert np.allclose(fstar, lag, rtol=1e-6, atol=1e-6 * np.abs(lag).max())


def test_free_fall(moto):
    """No road forces: every body accelerates at -g, the bike does not rotate: tyre deflections grow at g."""
    q = moto.q_reference()
    q[8], q[10] = 0.4, 0.1
    u_in = np.zeros(21)
    u_in[I["g"]] = G
    ud = kane.udot(q, np.zeros(11), u_in, moto)
    expect = np.zeros(11)
    expect[2] = expect[3] = G
    assert np.allclose(ud, expect, atol=1e-9)


def test_static_equilibrium_loads(moto):
    """Upright at rest: tyre loads, fork force and swing-arm torque that hold the bike still satisfy
    the rigid-body balance: Fz_front + Fz_rear = m g and moments about the rear contact."""
    q = moto.q_reference()
    ws = kane.evaluate_all(q, np.zeros(11), moto)
    cols = [I["Ffwz"], I["Frwz"], I["Ffork"], I["Tsay"]]
    A = ws.Bf[:, cols]
    b = -ws.Bf[:, I["g"]] * G
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    assert np.allclose(A @ x, b, atol=1e-8)          # all 11 equations balanced by these 4 inputs
    ffz, frz = x[0], x[1]
    m = moto.total_mass_kg
    assert ffz + frz == pytest.approx(m * G, rel=1e-9)
    # moment about the rear contact: front load x wheelbase = weight x CoM distance
    pts = moto.points_ref
    xm = (sum(moto.mass[i] * pts[n][0] for i, n in enumerate("ABCF")) + moto.mass[4] * pts["D"][0]
          + moto.mass[5] * pts["G"][0]) / m
    wb = kane.kinematic_outputs(q, np.zeros(11), moto)["wheelbase_m"]
    assert ffz * wb == pytest.approx(m * G * xm, rel=1e-6)


def test_energy_conserved_without_dissipation(moto):
    """Springs on the fork, swing-arm and tyres (vertical only, frictionless road), no damping:
    kinetic + potential energy is constant along an RK4 trajectory."""
    kf, ks, kt3, kt4 = 2.0e4, 3.0e3, 1.5e5, 1.9e5
    q0 = moto.q_reference()

    def inputs(q):
        u_in = np.zeros(21)
        u_in[I["g"]] = G
        u_in[I["Ffork"]] = -kf * (q[0] - q0[0] + 0.02)
        u_in[I["Tsay"]] = -ks * (q[1] - q0[1] + 0.05)
        u_in[I["Ffwz"]] = kt3 * q[2]
        u_in[I["Frwz"]] = kt4 * q[3]
        return u_in

    def energy(q, u):
        ws = kane.evaluate_all(q, u, moto)
        T = 0.5 * u @ ws.K @ u
        # potential: gravity from the generalised gravity force is not integrable by hand; use heights
        z = _heights(q)
        V = G * (moto.mass @ z) + 0.5 * kf * (q[0] - q0[0] + 0.02) ** 2 + 0.5 * ks * (q[1] - q0[1] + 0.05) ** 2 \
            + 0.5 * kt3 * q[2] ** 2 + 0.5 * kt4 * q[3] ** 2
        return T + V

    def _heights(q):
        mu, _ = kane.solve_mu(q, moto.p, 0.0)
        pos = kane.body_kinematics(q, np.zeros(11), moto.p, mu, 0.0)[1]
        return pos[1:7, 2]

    def f(x):
        q, u = x[:11], x[11:]
        return np.r_[u, kane.udot(q, u, inputs(q), moto)]

    q = q0.copy()
    q[2], q[3], q[8] = 0.004, 0.006, 0.05
    u = np.zeros(11)
    u[6], u[5], u[4], u[8], u[10] = 10.0, 10 / 0.297, 10 / 0.282, 0.2, 0.5
    x = np.r_[q, u]
    e0 = energy(q, u)
    dt = 2e-4
    for _ in range(1000):
        k1 = f(x); k2 = f(x + dt / 2 * k1); k3 = f(x + dt / 2 * k2); k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    e1 = energy(x[:11], x[11:])
    assert abs(e1 - e0) < 1e-6 * abs(e0)
    assert abs(x[2] - q[2]) > 1e-4                   # something actually moved


def test_kinematic_outputs_rolling_and_contact_migration(moto, meijaard):
    k = kane.kinematic_outputs(meijaard.q_reference(), np.zeros(11), meijaard)
    assert k["wheelbase_m"] == pytest.approx(1.02, abs=1e-12)
    assert k["trail_m"] == pytest.approx(0.08, abs=1e-12)
    # pure rolling at 10 m/s: no slip at either contact
    q = moto.q_reference()
    u = np.zeros(11)
    ref = kane.kinematic_outputs(q, u, moto)
    u[6], u[4], u[5] = 10.0, 10.0 / ref["loaded_radius_front_m"], 10.0 / ref["loaded_radius_rear_m"]
    k = kane.kinematic_outputs(q, u, moto)
    for s in ("front", "rear"):
        assert abs(k[f"slip_vel_{s}_x"]) < 1e-9 and abs(k[f"slip_vel_{s}_y"]) < 1e-9
        assert k[f"centre_vel_{s}_x"] == pytest.approx(10.0)
    # torus crown: at roll phi the rear centre height is (R - rc) cos phi + rc - q4 and the wheel
    # cambers with the frame; the contact moves to the side the bike leans to (-y for positive roll)
    q[8], q[3] = math.radians(50), 0.004
    k = kane.kinematic_outputs(q, np.zeros(11), moto)
    R, rc = moto.rear.radius_m, moto.rear.crown_radius_m
    assert k["camber_rear_rad"] == pytest.approx(math.radians(50))
    assert k["loaded_radius_rear_m"] == pytest.approx(math.hypot((R - rc) * math.sin(math.radians(50)),
                                                                   (R - rc) * math.cos(math.radians(50)) + rc - 0.004))
    assert abs(k["S_z"]) < 1e-12
    assert k["camber_front_rad"] == pytest.approx(math.radians(50), abs=0.05)
    # steering left at speed points the front contact frame left of the rear (kinematic steer > 0)
    q[8], q[10] = 0.0, math.radians(5)
    k = kane.kinematic_outputs(q, np.zeros(11), moto)
    assert 0 < k["kin_steer_rad"] < math.radians(5)


def test_imu_reads_gravity_at_rest(moto):
    q = moto.q_reference()
    acc, sf, w = kane.imu_kinematics(q, np.zeros(11), np.zeros(11), moto)
    assert np.allclose(acc, 0) and np.allclose(w, 0)
    assert np.allclose(sf, [0, 0, G], atol=1e-5)   # mu ~ 0 in the reference pose


def test_contact_migrates_along_the_tir_profile():
    """With contact_profile tir (thesis Tables 5.9/5.10) the rear contact point sits, in the wheel frame,
    at observer.tyre.profile.TyreProfile.loaded_contact(gamma, q4), and the front one on the road."""
    from pathlib import Path

    from observer.model.params import load_bike
    from observer.tyre.profile import TyreProfile

    root = Path(__file__).resolve().parents[2]
    bp = load_bike(root / "configs/bikes/cbr600rr.yaml")
    if bp.rear.contact_profile != "tir":
        pytest.skip("cbr600rr tyres do not use the .tir profile")
    prof = TyreProfile.from_tir(bp.rear.tir)
    for roll in np.radians([0.0, 20.0, 50.0]):
        q = bp.q_reference()
        q[8], q[3] = roll, 0.008
        mu, _ = kane.solve_mu(q, bp.p, 0.0)
        _, pos, _, _, _, _, rot, _ = kane.body_kinematics(q, np.zeros(11), bp.p, mu, 0.0)
        rW = rot[0].T @ (pos[8] - pos[5])             # T - rear centre in the rear-wheel frame D
        y, z = prof.loaded_contact(roll, 0.008)
        assert np.allclose(rW, [0.0, y, -z], atol=1e-12)
        assert abs(pos[7, 2]) < 1e-12                 # front contact on the road


def test_tyre_moments_act_with_the_carrier_not_the_wheel_spin(moto):
    """Mx, Mz act on the contact patch, which turns with the fork (front) / swing-arm (rear), not with the
    wheel spin (thesis 4.10: the angular velocities of S and U exclude u5): no spin row, and their power is
    M . omega_carrier. On the spinning, cambered wheel Mz would drive it with Mz sin(camber)."""
    from observer.model.generated.kinematics_gen import ROT_NAMES
    q = moto.q_reference()
    q[8], q[10] = math.radians(50.0), math.radians(-1.0)
    u = np.zeros(11)
    u[4], u[5], u[6], u[8], u[9], u[10] = 66.0, 64.0, 20.0, 0.3, -0.46, 0.2
    ws = kane.evaluate_all(q, u, moto)
    assert ws.Bf[4, I["Tfwz"]] == 0.0 and ws.Bf[5, I["Trwz"]] == 0.0
    assert ws.Bf[4, I["Tfwx"]] == 0.0 and ws.Bf[5, I["Trwx"]] == 0.0
    mu, res = kane.solve_mu(q, moto.p, 0.0)
    z, pos, jac, acc, wmat, alc, rot, gy = kane.body_kinematics(q, u, moto.p, mu, (-res[1:12] / res[12]) @ u)
    for col, body in ((I["Tfwz"], "F"), (I["Trwz"], "B")):
        w_carrier = wmat[ROT_NAMES.index(body)] @ z
        assert ws.Bf[:, col] @ u == pytest.approx(w_carrier[2], rel=1e-9, abs=1e-12)
    assert abs(ws.Bf[10, I["Tfwz"]]) > 0.3        # Mz still turns the steering
