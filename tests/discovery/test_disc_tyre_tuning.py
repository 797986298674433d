"""The thesis's case (5.4.1, Figs. 5.14-5.16) at steady-turn level: initial tyres against a bike on the
tuned tyres; the steering-vs-roll error is found, the Fy parameters are re-fitted by golden section, the
held-out gain is significant."""
import numpy as np
import pytest

from observer.discovery.tyre_tuning import _tyres, steady_steer_rad, thesis_tyre_case


def test_turning_geometry_matches_the_thesis_example():
    # 7.5: W = 1.3789 m, alpha_F = -1.5401e-3, alpha_R = -14.4216e-3 (thesis signs), R = 43.98 m -> delta' = -18.4653e-3
    w, a_f, a_r, r = 1.3789, 1.5401e-3, 14.4216e-3, -43.98
    # R is printed to 4 digits (43.98 m): d(delta')/dR = W/R^2 = 7e-4 rad/m, so +-0.005 m is +-3.6e-6 rad
    assert np.arctan(np.tan(a_r) + w / r) - a_f == pytest.approx(-18.4653e-3, abs=5e-6)


def test_initial_tyres_steer_into_the_turn_and_tuned_ones_do_not():
    roll = np.radians([50.0, -50.0])
    v = np.array([30.0, 30.0])
    init = np.degrees(steady_steer_rad(*_tyres("initial"), roll, v))
    tuned = np.degrees(steady_steer_rad(*_tyres("tuned"), roll, v))
    # Fig. 5.14: the initial model holds ~2 deg into the turn at full lean; measured ~0.15 deg the other way
    assert np.all(init * np.sign(roll) < -1.0)
    assert np.all(tuned * np.sign(roll) > 0.0) and np.all(np.abs(tuned) < 0.5)


def test_golden_section_refit_of_table_5_5_gives_a_held_out_gain():
    res = thesis_tyre_case(n_laps=4, seed=0)
    assert res.signature_p < 1e-6                           # the steer error depends on roll (Fig. 5.14)
    assert res.gain.confidence > 0.95
    assert res.rmse_after_deg < 0.2 * res.rmse_before_deg     # Fig. 5.16
    assert res.fit_after_pct > 70.0 > res.fit_before_pct
    # the refitted model steers like the measured bike at full lean (not into the turn, Fig. 5.16); the
    # parameters themselves are not unique (5.4.1: "many parameter configurations ... similar results")
    c = res.curves
    lean = np.abs(c["roll_rad"]) > 0.75
    assert np.all(np.abs(c["after_rad"][lean] - c["measured_rad"][lean]) < np.radians(0.5))
    assert res.parameters_after != res.parameters_before
