"""NIS of a consistent filter sits inside chi-square bounds; of an inconsistent one it does not."""
import dataclasses

import numpy as np
import pytest
from scipy.stats import chi2

from observer.estimator.innovations import (
    InnovationLog, RunningNis, nis_mean_bounds, nis_report, nis_sample_bounds, nis_scalar,
    nis_vector, windowed_mean)
from observer.estimator.wheel_speed_kf import (
    O_NIS_F, O_NIS_JOINT, O_NIS_R, O_S_F, O_USED_F, O_Y_F, WheelSpeedKFParams, process_noise,
    run_wheel_kf)

FS = 800.0


def model_data(params, n, seed):
    """Data drawn from exactly the filter's own model (process noise Q, measurement noise R)."""
    rng = np.random.default_rng(seed)
    dt = params.dt_s
    Q = process_noise(dt, params.q_accel_m2ps3, params.q_bias_m2ps5)
    Lq = np.linalg.cholesky(Q)
    x0_mean = np.array([20.0, 0.0])
    x = x0_mean + np.linalg.cholesky(params.initial_covariance()) @ rng.normal(size=2)
    a = 3.0 * np.sin(np.arange(n) / FS)
    z_f = np.empty(n)
    z_r = np.empty(n)
    for k in range(n):
        x = np.array([x[0] + dt * (x[1] + a[k]), x[1]]) + Lq @ rng.normal(size=2)
        z_f[k] = x[0] + rng.normal(0, params.sigma_front_mps)
        z_r[k] = x[0] + rng.normal(0, params.sigma_rear_mps)
    return x0_mean, a, z_f, z_r


def run(params, x0, a, z_f, z_r):
    n = len(a)
    one, zero = np.ones(n), np.zeros(n)
    _, _, outs = run_wheel_kf(params.packed(), x0, params.initial_covariance(), a, z_f, z_r,
                              one, one, one, one, zero, zero)
    return outs


@pytest.fixture(scope="module")
def consistent_params():
    # constant R (no slip inflation) so that the data can be drawn from exactly the filter's model
    return dataclasses.replace(WheelSpeedKFParams.load().continuous(), k_slip=0.0,
                               k_accel_front=0.0, k_accel_rear=0.0)


@pytest.fixture(scope="module")
def data(consistent_params):
    return model_data(consistent_params, 16000, seed=7)


def test_consistent_filter_nis_inside_bounds(consistent_params, data):
    outs = run(consistent_params, *data)
    joint = nis_report(outs[:, O_NIS_JOINT], 2, channel="wheels", window=400)
    assert joint.consistent, joint
    assert 0.9 < joint.mean_nis / 2 < 1.1
    assert joint.fraction_outside_sample == pytest.approx(0.05, abs=0.015)
    assert joint.fraction_outside_window <= 0.15
    for col in (O_NIS_F, O_NIS_R):
        rep = nis_report(outs[:, col], 1, window=400)
        assert rep.consistent, rep


def test_inconsistent_filter_nis_outside_bounds(consistent_params, data):
    # the filter believes the wheel speeds 3x better than they are: NIS far above the bounds
    over = dataclasses.replace(consistent_params, sigma_front_mps=consistent_params.sigma_front_mps / 3,
                               sigma_rear_mps=consistent_params.sigma_rear_mps / 3, gate_nis=1e12)
    rep = nis_report(run(over, *data)[:, O_NIS_JOINT], 2, window=400)
    assert not rep.consistent and rep.mean_nis > rep.mean_bounds[1]
    assert rep.fraction_outside_window > 0.9
    # and 3x too pessimistic: NIS below the bounds
    under = dataclasses.replace(consistent_params, sigma_front_mps=consistent_params.sigma_front_mps * 3,
                                sigma_rear_mps=consistent_params.sigma_rear_mps * 3)
    rep = nis_report(run(under, *data)[:, O_NIS_JOINT], 2, window=400)
    assert not rep.consistent and rep.mean_nis < rep.mean_bounds[0]


def test_bounds_are_chi_square():
    lo, hi = nis_sample_bounds(1, 0.05)
    assert lo == pytest.approx(9.820691171752555e-4)          # chi2(1) 2.5 % point
    assert hi == pytest.approx(5.023886187314888)
    lo, hi = nis_mean_bounds(2, 100, 0.05)
    assert lo == pytest.approx(chi2.ppf(0.025, 200) / 100) and hi == pytest.approx(chi2.ppf(0.975, 200) / 100)
    assert lo < 2 < hi
    with pytest.raises(ValueError):
        nis_mean_bounds(1, 0)


def test_nis_helpers():
    assert nis_scalar(2.0, 4.0) == pytest.approx(1.0)
    S = np.array([[2.0, 0.5], [0.5, 1.0]])
    nu = np.array([1.0, -1.0])
    assert nis_vector(nu, S) == pytest.approx(nu @ np.linalg.inv(S) @ nu)
    assert np.allclose(windowed_mean(np.arange(5.0), 2), [0.0, 0.5, 1.5, 2.5, 3.5])


def test_innovation_log_columns_and_report(consistent_params, data):
    outs = run(consistent_params, *data)
    log = InnovationLog({"wheel_front": 1, "fork": 1}, capacity=16)
    for k in range(len(outs)):
        log.record("wheel_front", outs[k, O_Y_F], outs[k, O_S_F], bool(outs[k, O_USED_F]))
        log.end_step()              # fork never recorded: NaN
    cols = log.columns()
    assert set(cols) == {f"{p}_{c}" for p in ("innov", "innov_var", "nis", "innov_used")
                         for c in ("wheel_front", "fork")}
    assert len(cols["nis_wheel_front"]) == len(outs)
    assert np.allclose(cols["nis_wheel_front"], outs[:, O_NIS_F])
    assert np.isnan(cols["nis_fork"]).all()
    rep = log.report(window=400)
    assert set(rep) == {"wheel_front"} and rep["wheel_front"].consistent
    with pytest.raises(KeyError, match="unknown channel 'gyro'"):
        log.record("gyro", 0.0, 1.0)


def test_running_nis_matches_trailing_mean():
    rng = np.random.default_rng(0)
    x = rng.chisquare(1, 500)
    r = RunningNis(1, 50)
    means = [r.update(v) for v in x]
    assert np.allclose(means, windowed_mean(x, 50))
    assert r.full and r.inside
    m = r.mean
    assert r.update(float("nan")) == m          # held samples carry no information: skipped
    for _ in range(50):
        r.update(10.0)
    assert not r.inside
