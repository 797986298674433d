"""Residual statistics on synthetic series with known properties."""
import numpy as np
import pytest

from observer.discovery.residuals import (autocorrelation, bin_by, cross_correlation, estimate_delay_s,
                                          lap_distance_average, ljung_box, nis_check, robust_trend)
from observer.discovery.signals import lowpass


def test_autocorrelation_of_ar1_matches_theory():
    rng = np.random.default_rng(0)
    phi, n = 0.6, 200_000
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0]
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    r = autocorrelation(x, 5)
    assert r[0] == pytest.approx(1.0)
    assert np.allclose(r[1:], phi ** np.arange(1, 6), atol=0.01)


def test_ljung_box_accepts_white_at_nominal_rate_and_rejects_coloured():
    rng = np.random.default_rng(1)
    n, trials = 1000, 400
    white_rejections = sum(ljung_box(rng.standard_normal(n), lags=20).p_value < 0.05 for _ in range(trials))
    rate = white_rejections / trials
    # binomial(400, 0.05): 95 % of draws within ~[0.029, 0.071]; allow a little more
    assert 0.02 <= rate <= 0.085, rate
    coloured_rejections = 0
    for _ in range(100):
        e = rng.standard_normal(n)
        x = e.copy()
        x[1:] += 0.3 * e[:-1]          # MA(1): weakly coloured
        coloured_rejections += ljung_box(x, lags=20).p_value < 0.05
    assert coloured_rejections >= 95


def test_cross_correlation_bound_and_peak():
    rng = np.random.default_rng(2)
    n = 20_000
    x = rng.standard_normal(n)
    y = np.roll(x, 25) + rng.standard_normal(n)
    cc = cross_correlation(x, y, 100, fs_hz=800.0)
    lag, rho = cc.peak()
    assert lag == 25 and rho > 0.6
    assert cc.bound == pytest.approx(1.96 / np.sqrt(n), rel=0.1)
    # independent white series: about 5 % of lags exceed the bound
    z = rng.standard_normal(n)
    frac = cross_correlation(x, z, 400).significant().mean()
    assert frac < 0.12


@pytest.mark.parametrize("delay_samples", [7.0, 13.4, 31.7])
def test_delay_estimator_finds_a_planted_delay_within_one_sample(delay_samples):
    rng = np.random.default_rng(3)
    fs, n = 800.0, 40_000
    base = lowpass(rng.standard_normal(n + 200), 8.0, fs) * 50     # a speed-like smooth signal
    t = np.arange(n + 200) / fs
    ref = base[100:-100]
    delayed = np.interp(t[100:-100] - delay_samples / fs, t, base) + 0.002 * rng.standard_normal(n)
    d, rho = estimate_delay_s(ref, delayed, fs, max_delay_s=0.1)
    assert abs(d * fs - delay_samples) < 1.0
    assert rho > 0.5


def test_nis_check_consistent_and_inflated():
    rng = np.random.default_rng(4)
    nis = rng.chisquare(3, 5000)
    assert nis_check(nis, 3).consistent
    assert nis_check(nis, 3).fraction_inside == pytest.approx(0.95, abs=0.015)
    assert not nis_check(2.0 * nis, 3).consistent


def test_robust_trend_ignores_spikes():
    rng = np.random.default_rng(5)
    t = np.linspace(0, 100, 8000)
    x = 0.3 + 0.01 * (t - 50) + 0.05 * rng.standard_normal(len(t))
    x[::97] += 20.0                                   # kerb strikes
    tr = robust_trend(t, x)
    assert tr.bias == pytest.approx(0.3, abs=0.01)
    assert tr.drift_per_s == pytest.approx(0.01, abs=5e-4)
    assert tr.drift_z > 10


def test_bins_detect_a_dependence_on_roll_and_not_on_noise():
    rng = np.random.default_rng(6)
    roll = rng.uniform(-0.9, 0.9, 20_000)
    e = 0.5 * roll + 0.2 * rng.standard_normal(len(roll))
    b = bin_by(e, roll, 10)
    assert b.p_value < 1e-10 and b.slope == pytest.approx(0.5, abs=0.02)
    assert bin_by(rng.standard_normal(len(roll)), roll, 10).p_value > 1e-3


def test_lap_distance_average_separates_track_from_noise():
    rng = np.random.default_rng(7)
    laps, per = 6, 4000
    frac = np.tile(np.linspace(0, 1, per, endpoint=False), laps)
    lap_id = np.repeat(np.arange(laps), per)
    track = 0.3 * np.sin(2 * np.pi * 3 * frac)
    prof = lap_distance_average(track + 0.1 * rng.standard_normal(len(frac)), frac, lap_id, nbins=100)
    assert prof.split_half_corr > 0.95 and prof.repeat_fraction > 0.7
    noise = lap_distance_average(rng.standard_normal(len(frac)), frac, lap_id, nbins=100)
    assert abs(noise.split_half_corr) < 0.4 and noise.repeat_fraction < 0.1
