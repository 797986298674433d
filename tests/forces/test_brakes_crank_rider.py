"""Brakes (6.6.10), crankshaft torques (4.5.3), rider offset and surrogate channels (4.6)."""
import math

import numpy as np
import pytest

from observer.forces.brakes import brake_torques
from observer.forces.crank import crank_frame_torques
from observer.forces.rider import frame_com_lateral_offset_m, frame_com_offset_estimate_m, rider_roll_torque_nm, surrogate_accelerations


def test_brake_torque_is_pressure_times_constant_and_opposes_rotation(bike):
    b = bike.brakes
    tf, tr = b.torques_nm(12.0, 3.0, 100.0, 95.0)
    assert tf == pytest.approx(-37.0 * 12.0) and tr == pytest.approx(-9.0 * 3.0)
    tf, tr = b.torques_nm(12.0, 3.0, -100.0, -95.0)          # rolling backwards
    assert tf == pytest.approx(37.0 * 12.0) and tr == pytest.approx(9.0 * 3.0)
    assert b.torques_nm(0.0, -0.5, 100.0, 100.0) == (0.0, 0.0)   # no (or negative) pressure, no torque


def test_brake_torque_is_continuous_through_standstill(bike):
    b = bike.brakes
    w = np.linspace(-3, 3, 601)
    t = np.array([brake_torques(10.0, 0.0, x, 0.0, 37.0, 9.0, b.hold_speed_radps)[0] for x in w])
    assert np.max(np.abs(np.diff(t))) < 37 * 10 / b.hold_speed_radps * 0.011
    assert brake_torques(10.0, 0.0, 0.0, 0.0, 37.0, 9.0, 2.0)[0] == 0.0


def test_crank_inertial_and_gyroscopic_torques():
    i, w, a = 0.01, 1400.0, 120.0
    tx, ty, tz = crank_frame_torques(i, w, a, 0.5, -0.3)
    assert ty == pytest.approx(-i * a)                    # reaction to spinning the crank up
    assert tz == pytest.approx(-i * w * 0.5)              # rolling right -> yaw-right torque on the frame
    assert tx == pytest.approx(i * w * -0.3)              # right-hand turn -> pushes the bike upright
    # equals -(I alpha y + omega x H)
    h = np.array([0.0, i * w, 0.0])
    expect = -(np.array([0.0, i * a, 0.0]) + np.cross([0.5, 0.0, -0.3], h))
    assert (tx, ty, tz) == pytest.approx(tuple(expect))


def test_reflected_crank_inertia(bike):
    assert bike.rear_reflected_inertia_kgm2(4, True) == pytest.approx(0.010 * 8.92424 ** 2, rel=1e-4)
    assert bike.rear_reflected_inertia_kgm2(4, False) == 0.0
    assert bike.rear_reflected_inertia_kgm2(0, True) == 0.0


def test_eq_4_11_worked_example():
    # leaning right: wheelbase line 70 mm right of the centre plane, combined CoM 0.55 m above it,
    # IMU a_y = -1.52, a_z = 13.9 m/s^2; M_M = 270 kg, M_A = 219.6 kg
    y = -0.070 + 0.55 * -1.52 / 13.9                    # eq. 4.8: -0.13014 m
    assert y == pytest.approx(-0.13014, abs=1e-5)
    a_y = frame_com_lateral_offset_m(-1.52, 13.9, -0.070, 0.55, 270.0, 219.6)
    assert a_y == pytest.approx(270.0 / 219.6 * y)
    assert a_y == pytest.approx(-0.16001, abs=1e-5)


def test_eq_4_11_against_the_fig_4_15_geometry():
    # place the combined CoM at lateral offset Y (bike axes) and height Z above W (at T_y); the
    # resultant a_r runs from W through the CoM, so in bike axes a_y / a_z = (Y - T_y) / Z
    m_total, m_a = 270.0, 219.6
    for Y, ty, z, ar in ((-0.12, -0.07, 0.55, 13.0), (0.05, 0.03, 0.6, 10.0)):
        th = math.atan2(Y - ty, z)
        ay, az = ar * math.sin(th), ar * math.cos(th)
        assert frame_com_lateral_offset_m(ay, az, ty, z, m_total, m_a) * m_a / m_total == pytest.approx(Y)


def test_surrogate_channels():
    g = 9.81
    ay, az = surrogate_accelerations(0.0, 20.0, 0.0, 1.9, g)
    assert (ay, az) == pytest.approx((0.0, g))
    # right-hand turn at 45 deg resultant: a_c = g; roll 0.8 rad
    v, omega = 20.0, -g / 20.0
    ay, az = surrogate_accelerations(0.8, v, omega, 1.9, g)
    assert ay == pytest.approx(-1.9 * 0.8)                 # rider inside (right): -y in ISO
    ar = g / math.cos(math.atan(v * omega / g))
    assert az == pytest.approx(math.sqrt(ar ** 2 - ay ** 2))
    assert ar == pytest.approx(math.sqrt(2) * g)


def test_rider_roll_torque_sign():
    # A's mass centre moved left while upright: weight rolls the bike to the left (negative roll)
    assert rider_roll_torque_nm(0.05, 219.6, 9.81) == pytest.approx(-219.6 * 0.05 * 9.81)
    assert rider_roll_torque_nm(-0.05, 219.6, 9.81) > 0


def test_offset_estimate_is_clipped_and_ignores_low_az():
    g = 9.81
    assert frame_com_offset_estimate_m(-1.52, 13.9, -0.07, 0.55, 270.0, 219.6, 0.25, g) == pytest.approx(-0.16001, abs=1e-5)
    assert frame_com_offset_estimate_m(-9.0, 9.81, -0.07, 0.55, 270.0, 219.6, 0.25, g) == -0.25
    assert frame_com_offset_estimate_m(-1.0, 1.0, -0.07, 0.55, 270.0, 219.6, 0.25, g) == 0.0
    # the cut-off is g/4 of the given gravity, not a fixed number
    assert frame_com_offset_estimate_m(-0.1, 2.6, -0.07, 0.55, 270.0, 219.6, 0.25, g) != 0.0
    assert frame_com_offset_estimate_m(-0.1, 2.6, -0.07, 0.55, 270.0, 219.6, 0.25, 4 * 2.7) == 0.0
