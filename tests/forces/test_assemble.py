"""The assembled input vector u_in (Table 4.9) against the individual modules."""
import math

import numpy as np
import pytest

from observer.forces import DRIVER_NAMES, TYRE_NAMES, frame_angular_velocity_approx
from observer.forces.aero import aero_forces, wheel_drag_torques
from observer.forces.crank import crank_frame_torques
from observer.model.layout import INPUT_INDEX as I, N_INPUT


def state(bike, v=30.0, roll=0.0, roll_rate=0.0, yaw_rate=0.0):
    q = np.zeros(11)
    u = np.zeros(11)
    q[0], q[1], q[8] = 0.08, 0.12, roll
    u[0], u[1] = -0.2, 0.3
    u[4], u[5] = v / bike.rolling_radius_front_m, v / bike.rolling_radius_rear_m
    u[6] = v
    u[8], u[9] = roll_rate, yaw_rate
    u[10] = 0.4                     # steer rate: the steering damper acts
    return q, u


def test_entries_come_from_their_modules(bike):
    q, u = state(bike, roll=0.4, roll_rate=0.3, yaw_rate=-0.2)
    tyre = np.arange(1.0, 11.0) * 10.0
    d = bike.driver(throttle=0.5, gear=3, brake_front_bar=4.0, brake_rear_bar=1.0, steer_torque_nm=-7.0,
                    rider_offset_m=-0.05, du6dt_radps2=2.0)
    ui, diag = bike.u_in(q, u, d, tyre)
    assert ui.shape == (N_INPUT,)
    for k, name in enumerate(("Ffwx", "Ffwy", "Ffwz", "Frwx", "Frwy", "Frwz")):
        assert ui[I[name]] == tyre[k]
    assert (ui[I["Tfwx"]], ui[I["Tfwz"]], ui[I["Trwx"]], ui[I["Trwz"]]) == tuple(tyre[6:10])
    lift, drag = aero_forces(30.0, bike.aero.as_array())
    assert (ui[I["Flift"]], ui[I["Fdrag"]]) == pytest.approx((lift, drag))
    assert ui[I["Ffork"]] == pytest.approx(bike.front.fork_force_n(0.08, -0.2))
    ratio = bike.gearbox.overall_ratio(3)
    rpm = u[5] * ratio * 60 / (2 * math.pi)
    assert diag[0] == pytest.approx(rpm)
    t_e = bike.engine.torque_nm(rpm, 0.5)
    t_drive = ratio * t_e * bike.gearbox.efficiency
    assert diag[1] == pytest.approx(t_e) and diag[2] == pytest.approx(t_drive)
    assert ui[I["Tsay"]] == pytest.approx(bike.rear.swingarm_torque_nm(0.12, 0.3) + bike.chain.torque_nm(0.12, t_drive))
    bf, br = bike.brakes.torques_nm(4.0, 1.0, u[4], u[5])
    df, dr = wheel_drag_torques(u[4], u[5], bike.aero.as_array())
    assert ui[I["Tfwy"]] == pytest.approx(bf + df)
    assert ui[I["Trwy"]] == pytest.approx(t_drive + br + dr)
    w = frame_angular_velocity_approx(q, u)
    assert w == pytest.approx([0.3, -0.2 * math.sin(0.4), -0.2 * math.cos(0.4)])
    tx, ty, tz = crank_frame_torques(bike.crank.signed_inertia_kgm2, ratio * u[5], ratio * 2.0, w[0], w[2])
    f_z = math.hypot(9.81, 30.0 * -0.2)
    assert ui[I["Tmfx"]] == pytest.approx(tx - bike.frame_mass_kg * -0.05 * f_z)
    assert (ui[I["Tmfy"]], ui[I["Tmfz"]]) == pytest.approx((ty, tz))
    assert ui[I["Tsteer"]] == pytest.approx(-7.0 - bike.steering_damping_nmspr * u[10])
    assert ui[I["g"]] == 9.81


def test_neutral_clutch_out_and_direct_torque(bike):
    q, u = state(bike)
    for d in (bike.driver(throttle=1.0, gear=0), bike.driver(throttle=1.0, gear=4, clutch=0.0)):
        ui, diag = bike.u_in(q, u, d)
        assert diag[2] == 0.0
        assert ui[I["Tsay"]] == pytest.approx(bike.rear.swingarm_torque_nm(0.12, 0.3))
    ui, diag = bike.u_in(q, u, bike.driver(gear=0, clutch=0.0, engine_rpm_free=3000.0))
    assert diag[0] == 3000.0
    ui, diag = bike.u_in(q, u, bike.driver(gear=4, drive_mode=1.0, rear_torque_cmd_nm=420.0))
    assert diag[2] == 420.0


def test_engine_braking_in_gear(bike):
    q, u = state(bike, v=40.0)
    ui, diag = bike.u_in(q, u, bike.driver(throttle=0.0, gear=4))
    assert diag[1] < 0 and diag[2] < 0                   # closed throttle: negative torque at the wheel
    assert diag[3] > 0                                   # lower run: the chain extends the suspension
    assert ui[I["Trwy"]] < diag[2]                       # plus the mechanical drag


def test_driver_vector_names():
    assert len(DRIVER_NAMES) == 11 and len(TYRE_NAMES) == 10


def test_unknown_driver_input_is_named(bike):
    with pytest.raises(KeyError, match="throtle"):
        bike.driver(throtle=1.0)
