"""Roll step 0 -> 50 deg at 20 m/s on the full model (issue 5 item 4d; thesis 7.4.2, Fig. 7.11)."""
import numpy as np
import pytest

from observer.analysis import roll_step


@pytest.fixture(scope="module")
def step(bike):
    _, tr = roll_step.run(bike, t_end_s=3.0)
    return tr, roll_step.metrics(tr)


def test_counter_steer_sequence(step):
    tr, m = step
    assert m["counter_steer_start_s"] == pytest.approx(0.2, abs=0.05)      # thesis: at 0.2 s, to the left
    assert m["steer_peak_deg"] > 0.2                                        # steer left first (ISO +)
    assert m["steer_reversal_s"] == pytest.approx(0.56, abs=0.15)          # thesis 0.56 s: left -> right
    assert m["front_fy_initial_n"] > 0            # front Fy to the left at first (thesis frame: negative)
    assert m["front_fy_settled_n"] < -500         # then with the turn


def test_settled_steer_and_torque(step):
    tr, m = step
    assert abs(m["settled_roll_deg"] - 50.0) < 3.0
    assert m["settled_steer_deg"] == pytest.approx(-0.8, abs=0.25)          # thesis -0.8 deg
    assert m["settled_steer_torque_nm"] < 0       # into the turn, as the thesis's -7 N m (ours ~ -30: see docs)
    assert m["min_fork_mm"] > 20.0                # no fork bottoming in the turn-in


def test_ridden_turn_settles_on_the_steady_state_solution(bike, step):
    """The ridden roll step (3 s) ends on the steady turn the root finder gives at 20 m/s, 50 deg."""
    import math

    from observer.analysis.steady_turn import SteadyTurnSolver
    tr, m = step
    st = SteadyTurnSolver(bike.model).sweep([20.0], math.radians(m["settled_roll_deg"]))[0]
    assert m["settled_steer_torque_nm"] == pytest.approx(st.steer_torque_nm, abs=3.0)
    assert m["settled_steer_deg"] == pytest.approx(math.degrees(st.steer_rad), abs=0.1)
