"""Roll step on the scheduled vs the non-linear form (issue 5 item 4g)."""
import pytest

from observer.analysis import roll_step, scheduled_compare as sc


@pytest.mark.slow
def test_scheduled_follows_nonlinear_through_the_turn_in(bike):
    _, nl = roll_step.run(bike, 1.5)
    s = sc.run_scheduled(bike, 1.5)
    d = sc.differences(nl, s)
    assert d["roll_deg"]["max_abs"] < 0.5
    assert d["steer_deg"]["max_abs"] < 0.5
    assert d["fork_mm"]["max_abs"] < 3.0
    assert d["fy_front_n"]["max_abs"] < 600.0
