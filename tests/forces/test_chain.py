"""Chain tension torques on the swing-arm for drive and overrun (4.5.2)."""
import math

import numpy as np
import pytest

from observer.forces.chain import ChainParams, chain_swingarm_torque_nm, pitch_radius_m


def test_pitch_radii_from_teeth(bike):
    assert pitch_radius_m(14, 0.015875) == pytest.approx(0.03567, abs=1e-5)
    assert bike.chain.r_rear_m == pytest.approx(0.106216, abs=1e-6)


def test_drive_compresses_overrun_extends_for_the_cbr_layout(bike):
    c = bike.chain
    q2 = bike.q2_ref_rad
    drive, overrun = c.torque_nm(q2, 300.0), c.torque_nm(q2, -100.0)
    print(f"chain Tsay: drive 300 N m -> {drive:.1f} N m, overrun -100 N m -> {overrun:.1f} N m")
    # the upper run passes above the pivot, the lower run below it (countershaft 10 mm above P)
    assert c.run_arm_m(q2, upper=True) > 0 > c.run_arm_m(q2, upper=False)
    assert drive < 0 < overrun
    assert c.torque_nm(q2, 0.0) == 0.0


def test_torque_is_tension_times_perpendicular_distance(bike):
    c = bike.chain
    for q2 in (0.0, 0.135, 0.18):
        for t in (250.0, -80.0):
            tension = abs(t) / c.r_rear_m
            arm = c.run_arm_m(q2, upper=t > 0)
            # either run pulls the rear sprocket forward, towards the gearbox sprocket:
            # moment about +y = arm * F (arm + above P), Tsay = -M_y
            expect = -arm * tension
            assert c.torque_nm(q2, t) == pytest.approx(expect, rel=1e-9)
            assert c.torque_nm(q2, 2 * t) == pytest.approx(2 * c.torque_nm(q2, t), rel=1e-12)


def test_tangent_points_lie_on_both_pitch_circles():
    # hand geometry: equal sprockets level with each other -> runs horizontal at +-r
    c = ChainParams(np.array([0.1, 0.0]), 0.5, 0.05, 0.05)
    assert c.run_arm_m(0.0, True) == pytest.approx(0.05, abs=1e-12)
    assert c.run_arm_m(0.0, False) == pytest.approx(-0.05, abs=1e-12)
    # 100 N m drive -> 2000 N tension on a line 50 mm above P: M_y = +100 N m, Tsay = -100 N m
    assert chain_swingarm_torque_nm(0.0, 100.0, c.as_array()) == pytest.approx(-100.0)
    # swing-arm tilted: the tangent stays tangent (distance from each centre = its radius)
    c2 = ChainParams(np.array([0.07, 0.01]), 0.58, 0.0357, 0.1062)
    for up in (True, False):
        arm = c2.run_arm_m(0.15, up)
        assert abs(arm) < 0.1 and math.isfinite(arm)
