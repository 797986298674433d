"""Freewheel coast-down on the full non-linear model (issue 5 item 4a; thesis 4.5.5, 7.2).

Tolerance: p, q, r of a = p v^2 + q v + r within 10 % of eq. 4.2 (the issue's bound). The simulation
integrates the full Kane model (observer.model.kane) with all force modules and the linear tyre law,
60 -> 20 m/s, RK4 at 400 Hz.
"""
import numpy as np
import pytest

from observer.forces.aero import mechanical_drag_force_n
from observer.forces.coastdown import THESIS_PQR, simulate_freewheel


@pytest.fixture(scope="module")
def coast(cbr_path):
    return simulate_freewheel(cbr_path, 60.0, 20.0)


def test_fit_reproduces_the_thesis_coast_down(coast):
    ratios = [a / b for a, b in zip(coast.pqr, THESIS_PQR)]
    print(f"fit p, q, r = {coast.pqr}; ratio to thesis {np.round(ratios, 4)}; {coast.t_s[-1]:.1f} s")
    for r in ratios:
        assert r == pytest.approx(1.0, abs=0.10)
    # and the deceleration itself, point by point, within 3 %
    keep = coast.t_s > 0.5
    a_thesis = np.polyval(THESIS_PQR, coast.speed_mps[keep])
    assert np.max(np.abs(coast.accel_mps2[keep][1:-1] / a_thesis[1:-1] - 1.0)) < 0.03


def test_tyre_forces_carry_the_mechanical_drag_split(coast, bike):
    """Wheel spin: I alpha = T_wheel - Fx R. With Fr's wheel torques and the wheel-inertia share (which
    cancels the shear Ks I a that spins the wheels down), the tyres carry Fx = 0.1 Fr front, 0.9 Fr rear
    (backwards): in freewheel the wheels therefore roll very slightly slower than the road (4.5.5)."""
    p = bike.aero.as_array()
    keep = coast.t_s > 1.0
    fr = np.array([mechanical_drag_force_n(v, p) for v in coast.speed_mps[keep]])
    assert coast.fx_rear_n[keep] == pytest.approx(0.9 * fr, rel=0.05, abs=3.0)
    assert coast.fx_front_n[keep] == pytest.approx(0.1 * fr, rel=0.15, abs=3.0)
    assert np.all(coast.slip_rear[keep] < 0) and np.all(np.abs(coast.slip_rear[keep]) < 0.005)
    assert np.all(np.abs(coast.slip_front[keep]) < 0.002)


def test_suspension_settles_and_extends_as_the_aero_load_falls(coast):
    q1, q2, t = coast.fork_m, coast.swingarm_rad, coast.t_s
    late = t > 2.0
    assert np.all(np.isfinite(q1)) and np.all(np.abs(np.diff(q1[late])) < 1e-4)
    # drag at the centre of pressure unloads the front at speed: the fork compresses as v falls
    assert q1[late][-1] < q1[late][0] and q2[late][-1] > q2[late][0]
