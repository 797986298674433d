"""Steady turns at 45 deg roll (issue 5 item 4c; thesis 7.4.1, Fig. 7.10) and the turning radius (4e)."""
import math

import numpy as np
import pytest

from observer.analysis.roll_step import turning_radius
from observer.analysis.steady_turn import SteadyTurnSolver, crossing_speed


def test_crossing_speed_interpolates():
    assert crossing_speed([5, 10, 20], [4.0, 2.0, -2.0]) == pytest.approx(15.0)
    assert crossing_speed([5, 10], [1.0, 2.0]) is None


def test_sweep_solves_low_speed_by_continuation(bike):
    """The kinematic start fails at 5 m/s and 45 deg (radius ~3 m); continuation from 20 m/s solves it.
    Yaw rate ~ lateral acceleration / v: with the tyres' width the effective lean is below 45 deg."""
    turns = SteadyTurnSolver(bike.model).sweep([5.0, 20.0, 60.0], math.radians(45.0))
    for t in turns:
        assert t.residual < 1e-8
        a_y = -t.yaw_rate_radps * t.speed_mps
        assert 0.7 * 9.81 < a_y < 9.81            # right-hand turn, below g tan 45
    assert turns[0].steer_rad < -0.2               # tight turn at 5 m/s: steered right, ~19 deg
    assert abs(turns[1].steer_rad) < math.radians(2.0)


@pytest.mark.xfail(strict=True, reason="known difference (ARCHITECTURE, observer/analysis): with the thesis's "
                   "tuned D211 tyres and this parameter set the steady torque is into the turn at every speed "
                   "(-24 N m at 5 m/s .. -15 at 60 m/s); the thesis's low-speed torque is against the turn")
def test_fig_7_10_torque_changes_sign(bike):
    speeds = [5.0, 10.0, 20.0, 40.0, 60.0]
    tq = [t.steer_torque_nm for t in SteadyTurnSolver(bike.model).sweep(speeds, math.radians(45.0))]
    assert tq[0] > 0 and tq[-1] < 0 and crossing_speed(speeds, tq) is not None


def test_turning_radius_r1_r2_within_1pct(bike):
    """7.5: R1 (eq. 7.1) and R2 = v / omega within 1 % once A's lateral offset is allowed for (thesis:
    -44.0 vs -43.7 m with a 0.5 m offset); at the thesis's operating point (20 m/s, 50 deg, settled)."""
    st = SteadyTurnSolver(bike.model).sweep([20.0], math.radians(50.0))[0]
    r = turning_radius(bike.model, st.xr)
    assert r["R1_m"] < 0 and r["R2_m"] < 0
    assert r["corrected_rel_diff"] < 0.01
    assert -48.0 < r["R2_m"] < -40.0              # thesis -43.7 m
    assert -0.6 < r["com_A_offset_m"] < -0.2       # inside the contact line, thesis ~0.5 m
