"""The numba vehicle kernel equals the Python reference (kane + MF62TyreLaw + BikeForces.u_in), and
the RK4 step at 1600 Hz is stable on the stiffest poles (bump rubbers, tyre relaxation)."""
import math

import numpy as np
import pytest

from observer.config import config_path
from observer.forces.assemble import DRIVER_INDEX as D
from observer.model import kane
from observer.model.tyre_law import MF62TyreLaw, _omega_A
from observer.vehicle import Vehicle
from observer.vehicle import kernel as kn

BIKE = config_path("bikes", "cbr600rr.yaml")


@pytest.fixture(scope="module")
def veh():
    return Vehicle.from_bike_file(BIKE)


def _random_state(rng, bp):
    q = bp.q_reference()
    q[0] = rng.uniform(0.04, 0.11)
    q[1] += rng.uniform(-0.05, 0.04)
    q[2], q[3] = rng.uniform(0.003, 0.02, 2)
    q[4], q[5] = rng.uniform(-50, 50, 2)
    q[6], q[7] = rng.uniform(-300, 300, 2)
    q[8] = rng.uniform(-0.9, 0.9)
    q[9] = rng.uniform(-math.pi, math.pi)
    q[10] = rng.uniform(-0.08, 0.08)
    v = rng.uniform(3.0, 70.0)
    u = np.zeros(11)
    u[0:4] = rng.uniform(-0.3, 0.3, 4) * np.array([1, 1, 0.2, 0.2])
    u[4] = v / bp.front.radius_m * (1 + rng.uniform(-0.05, 0.05))
    u[5] = v / bp.rear.radius_m * (1 + rng.uniform(-0.05, 0.05))
    vl = rng.uniform(-0.5, 0.5)
    u[6] = v * math.cos(q[9]) - vl * math.sin(q[9])
    u[7] = v * math.sin(q[9]) + vl * math.cos(q[9])
    u[8], u[9], u[10] = rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-1.5, 1.5)
    slips = rng.uniform(-0.05, 0.05, 4)
    return q, u, slips


def _random_driver(rng, veh):
    engaged = rng.uniform() < 0.6
    return veh.driver(throttle=rng.uniform(0, 1), gear=float(rng.integers(1, 7)), clutch=1.0 if engaged else 0.0,
                      brake_front_bar=rng.uniform(0, 15), brake_rear_bar=rng.uniform(0, 5),
                      steer_torque_nm=rng.uniform(-20, 20), rider_offset_m=rng.uniform(-0.05, 0.05),
                      engine_rpm_free=rng.uniform(3000, 12000), du6dt_radps2=rng.uniform(-20, 20))


def test_kernel_equals_python_reference(veh):
    bp = veh.params
    law = MF62TyreLaw(bp)
    rng = np.random.default_rng(7)
    veh.env[kn.E_RATE_MAX] = 1e30          # the reference has no cap on the relaxation rate
    try:
        for _ in range(40):
            q, u, s = _random_state(rng, bp)
            drv = _random_driver(rng, veh)
            gear = int(drv[D["gear"]])
            engaged = drv[D["clutch"]] > 0.5
            k66 = law.forces.rear_reflected_inertia_kgm2(gear, engaged)
            # Python reference
            ws = kane.evaluate_all(q, u, bp)
            law.driver = drv
            u_in_ref, ds_ref = law.inputs_and_rates(q, u, ws.kin, s)
            udot_ref = kane.udot(q, u, u_in_ref, bp, k66)
            # kernel
            x = np.concatenate([q, u, s])
            veh.env[kn.E_K66] = k66
            xd = np.empty(kn.N_X)
            aux = np.empty(kn.N_AUX)
            kn.vehicle_derivative(x, drv, veh.mp, xd, aux)
            np.testing.assert_allclose(aux[kn.A_UIN:kn.A_UIN + 21], u_in_ref, rtol=1e-9, atol=1e-7)
            np.testing.assert_allclose(xd[:11], u, rtol=0, atol=0)
            np.testing.assert_allclose(xd[11:22], udot_ref, rtol=1e-8, atol=1e-6 * (1 + np.abs(udot_ref).max()))
            np.testing.assert_allclose(xd[22:], ds_ref, rtol=1e-8, atol=1e-8)
    finally:
        veh.env[kn.E_RATE_MAX] = veh.rate_hz
        veh.env[kn.E_K66] = 0.0


def _rk4_gain(z):
    return abs(1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24)


def _jacobian(veh, x0, drv, h=1e-7):
    n = kn.N_X
    J = np.empty((n, n))
    aux = np.empty(kn.N_AUX)
    for j in range(n):
        d = h * max(1.0, abs(x0[j]))
        xp, xm = x0.copy(), x0.copy()
        xp[j] += d
        xm[j] -= d
        fp, fm = np.empty(n), np.empty(n)
        kn.vehicle_derivative(xp, drv, veh.mp, fp, aux)
        kn.vehicle_derivative(xm, drv, veh.mp, fm, aux)
        J[:, j] = (fp - fm) / (2 * d)
    return J


@pytest.mark.parametrize("speed, roll, fork, shock", [(60.0, 0.0, None, None), (20.0, 0.6, None, None),
                                                       (40.0, 0.0, 0.006, -0.02),
                                                       (60.0, 0.0, -0.002, -0.04)])
def test_rk4_1600hz_is_stable_on_every_pole(veh, speed, roll, fork, shock):
    """Eigenvalues of the full 26-state Jacobian (tyre relaxation, wheel spin, tyre and suspension
    modes; the last two sit on both bump rubbers and on the end stops): every decaying pole decays under RK4 at 1600 Hz."""
    veh.steady_state(speed, roll)
    x0 = veh.x.copy()
    if fork is not None:
        x0[0] = fork                         # fork nearly fully compressed (bump rubber from 105 mm)
        x0[1] = shock                        # swing-arm near full bump (shock bump rubber)
    drv = veh.driver(drive_mode=1.0, clutch=1.0, gear=4.0)
    veh.env[kn.E_K66] = veh.forces.rear_reflected_inertia_kgm2(4, True)
    lam = np.linalg.eigvals(_jacobian(veh, x0, drv))
    veh.env[kn.E_K66] = 0.0
    z = lam * veh.dt
    fastest = np.max(np.abs(lam))
    assert fastest > 150.0                   # the stiff poles are in there (tyre, relaxation, stops)
    for zi in z:
        if zi.real < -1e-9:
            assert _rk4_gain(zi) < 1.0, f"pole {zi / veh.dt} s^-1 not damped by RK4 at 1600 Hz"
    print(f"\n{speed} m/s roll {roll}: fastest pole {fastest:.0f} 1/s, |lambda dt| max {np.abs(z).max():.3f}")


def test_steady_turn_holds(veh):
    """From the steady state with its torques held, the bike stays in the turn for 0.5 s."""
    info = veh.steady_state(20.0, 0.5)
    drv = veh.driver(drive_mode=1.0, rear_torque_cmd_nm=info["drive_torque_nm"],
                     steer_torque_nm=info["steer_torque_nm"], clutch=0.0)
    for _ in range(800):
        veh.step(drv)
    out = veh.outputs()
    assert out["roll_rad"] == pytest.approx(0.5, abs=2e-3)
    assert out["speed_mps"] == pytest.approx(20.0, abs=2e-3)
    assert out["yaw_rate_radps"] == pytest.approx(info["yaw_rate_radps"], rel=1e-2)


def test_truth_imu_in_a_steady_turn(veh):
    """IMU truth (point_kinematics) in a steady turn: the gyro reads the yaw rate resolved in the rolled
    frame, the accelerometer gravity plus the centripetal acceleration (magnitude sqrt(g^2 + (v r)^2),
    the IMU point's own path radius differing little), no angular acceleration."""
    info = veh.steady_state(20.0, 0.5)
    o = veh.outputs()
    r = info["yaw_rate_radps"]
    w = o["omega_a_radps"]
    mu = o["pitch_frame_mu_rad"]
    assert w[0] == pytest.approx(r * math.cos(0.5) * math.sin(mu), abs=1e-5)   # A pitched by mu
    assert w[1] == pytest.approx(r * math.sin(0.5), rel=1e-2)
    assert w[2] == pytest.approx(r * math.cos(0.5), rel=1e-2)
    f = np.linalg.norm(o["specific_force_ref_a_mps2"])
    assert f == pytest.approx(math.hypot(9.81, 20.0 * r), rel=0.01)
    assert np.abs(o["alpha_a_radps2"]).max() < 1e-6
    assert o["speed_mps"] == pytest.approx(math.hypot(20.0, info["lateral_speed_mps"]), abs=1e-9)
