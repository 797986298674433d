"""Lap-block bootstrap, fit %, golden section (5.4.1)."""
import numpy as np
import pytest

from observer.discovery.fitting import golden_section, tune_parameters
from observer.discovery.significance import block_bootstrap_gain, fit_percent, rmse


def laps_of_errors(rng, n_laps=8, per=2000, bias=0.0, scale=1.0):
    blocks = np.repeat(np.arange(n_laps), per)
    lap_level = rng.normal(0, 0.3, n_laps)[blocks]      # laps differ (a correlated error within the lap)
    e = scale * (rng.standard_normal(len(blocks)) + lap_level) + bias
    return e, blocks


def test_real_gain_gives_high_confidence():
    rng = np.random.default_rng(0)
    e_noise, blocks = laps_of_errors(rng)
    before = e_noise + 0.5                 # an offset the extension removes
    after = e_noise
    g = block_bootstrap_gain(before, after, blocks)
    assert g.confidence > 0.99 and g.p_value < 0.01
    assert g.before > g.after and g.relative_gain > 0.05


def test_no_gain_gives_low_confidence_on_most_seeds():
    confident = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        before, blocks = laps_of_errors(rng)
        after = before + 0.02 * rng.standard_normal(len(before))   # "extension" that only adds jitter
        g = block_bootstrap_gain(before, after, blocks)
        confident += g.confidence >= 0.95 and g.p_value <= 0.05
    assert confident <= 4


def test_bootstrap_uses_laps_not_samples():
    # one lap improves a lot, the others get a little worse: per-sample tests would call it a gain
    rng = np.random.default_rng(1)
    blocks = np.repeat(np.arange(6), 3000)
    before = rng.standard_normal(len(blocks))
    after = before * 1.03
    after[blocks == 0] = 0.1 * before[blocks == 0]
    g = block_bootstrap_gain(before, after, blocks)
    assert g.confidence < 0.95 or g.p_value > 0.05


def test_fit_percent():
    y = np.sin(np.linspace(0, 10, 1000))
    assert fit_percent(y, y) == pytest.approx(100.0)
    assert fit_percent(y, np.full_like(y, y.mean())) == pytest.approx(0.0)
    assert fit_percent(y, y + 0.1 * np.linalg.norm(y - y.mean()) / np.sqrt(len(y))) == pytest.approx(90.0, abs=1e-6)
    assert rmse(np.array([3.0, -3.0])) == pytest.approx(3.0)


def test_golden_section_finds_a_known_minimum_within_tolerance():
    f = lambda x: (x - 1.671) ** 2 + 0.3
    res = golden_section(f, 0.725, 2.175, tol=0.001, passes=100)
    assert abs(res.x - 1.671) < 0.001
    assert res.hi - res.lo <= 0.001


def test_golden_section_as_in_5_4_1_six_passes():
    # pDy1: bracket 0.5-1.5 x 1.45, tolerance 0.05 and six passes leave a bracket of 1.45 * 0.618^6
    f = lambda x: abs(x - 1.671) ** 1.5
    res = golden_section(f, 0.725, 2.175, tol=0.05, passes=6)
    assert res.passes == 6 and res.evaluations == 8
    assert res.hi - res.lo == pytest.approx(1.45 * 0.6180339887 ** 6, rel=1e-6)
    assert res.lo <= 1.671 <= res.hi
    assert abs(res.x - 1.671) < 0.5 * (res.hi - res.lo) + 1e-9


def test_tune_parameters_coordinatewise():
    target = {"pDy1": 1.671, "pKy1": -50.0 * 0.9}
    err = lambda p: ((p["pDy1"] - target["pDy1"]) / 1.45) ** 2 + ((p["pKy1"] - target["pKy1"]) / 22.8) ** 2
    best, res = tune_parameters(err, {"pDy1": 1.45, "pKy1": -40.0}, tol=0.001, passes=40)
    assert best["pDy1"] == pytest.approx(1.671, abs=0.005)
    assert best["pKy1"] == pytest.approx(-45.0, abs=0.1)
