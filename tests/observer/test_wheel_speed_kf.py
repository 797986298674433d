"""Wheel-speed Kalman filter (4.12): convergence on a synthetic braking/acceleration run with wheel
slip spikes, rejection of a slipping wheel, filterpy and numba versions agreeing."""
import dataclasses

import numpy as np
import pytest

from observer.estimator.wheel_speed_kf import (
    FilterpyWheelSpeedKF, O_NEW_F, O_NIS_F, O_NIS_JOINT, O_USED_F, O_USED_R, WheelSpeedKF, WheelSpeedKFParams,
    run_wheel_kf)

FS = 800.0
R_F, R_R = 0.300, 0.312          # rolling radii, m (thesis unloaded 303.2 / 320.4 mm, loaded less)
G = 9.81


def synthetic_run(seed: int = 1, duration_s: float = 24.0, spikes: bool = True):
    """Truth and logged signals of a straight-line run: accelerate 15 -> 45 m/s, brake hard, again.

    The model's acceleration is wrong by a slowly varying drag error plus noise (what the KF must
    absorb as bias); true tyre slip is proportional to the longitudinal acceleration on the loaded
    wheel, and there are wheelspin spikes (rear, +25 % for 0.2 s) and a front lock-up (-35 % for
    0.12 s) that the model knows nothing about.
    """
    rng = np.random.default_rng(seed)
    n = int(duration_s * FS)
    t = np.arange(n) / FS
    # acceleration profile: +4 m/s^2 for 7.5 s, -9 m/s^2 for ~3.3 s, coast, repeat
    period = 12.0
    ph = t % period
    a = np.where(ph < 7.5, 4.0, np.where(ph < 10.83, -9.0, 0.0))
    # smooth the steps a little (throttle/brake ramps of ~0.1 s)
    k = int(0.1 * FS)
    a = np.convolve(a, np.ones(k) / k, mode="same")
    v = 15.0 + np.cumsum(a) / FS
    kappa_r = np.where(a > 0, 0.03 * a / G, 0.01 * a / G)
    kappa_f = np.where(a < 0, 0.02 * a / G, 0.0)
    # the model's tyre slips: the smooth part, 20 % wrong (its tyre stiffness is not exact)
    model_kappa_f, model_kappa_r = 0.8 * kappa_f, 0.8 * kappa_r
    spin = np.zeros(n, bool)
    lock = np.zeros(n, bool)
    if spikes:
        for ts in (2.0, 14.5):
            spin[(t >= ts) & (t < ts + 0.2)] = True
            kappa_r[(t >= ts) & (t < ts + 0.2)] += 0.25
        for ts in (8.5, 20.5):
            lock[(t >= ts) & (t < ts + 0.12)] = True
            kappa_f[(t >= ts) & (t < ts + 0.12)] -= 0.35
    w_f = v * (1 + kappa_f) / R_F + rng.normal(0, 0.06 / R_F, n)
    w_r = v * (1 + kappa_r) / R_R + rng.normal(0, 0.09 / R_R, n)
    drag_error = 0.6 + 0.3 * np.sin(2 * np.pi * t / 20.0)     # model under-predicts drag
    a_model = a + drag_error + rng.normal(0, 0.3, n)
    return dict(t=t, v=v, a=a, a_model=a_model, w_f=w_f, w_r=w_r, kappa_f=kappa_f, kappa_r=kappa_r,
                model_kappa_f=model_kappa_f, model_kappa_r=model_kappa_r, spin=spin, lock=lock, drag_error=drag_error)


def run_numba(params, d, v0):
    n = len(d["t"])
    return run_wheel_kf(params.packed(), np.array([v0, 0.0]), params.initial_covariance(),
                        d["a_model"], d["w_f"], d["w_r"], np.full(n, R_F), np.full(n, R_R),
                        1 + d["model_kappa_f"], 1 + d["model_kappa_r"], d["model_kappa_f"],
                        d["model_kappa_r"])


@pytest.fixture(scope="module")
def params():
    # these synthetic wheel speeds are continuous (white noise, no pulse hold): see test_pulse_*
    return WheelSpeedKFParams.load().continuous()


@pytest.fixture(scope="module")
def run(params):
    d = synthetic_run()
    xs, ps, outs = run_numba(params, d, d["v"][0] + 3.0)    # start 3 m/s wrong
    return d, xs, ps, outs


def test_converges_from_a_wrong_start(run):
    d, xs, _, _ = run
    err = xs[:, 0] - d["v"]
    assert abs(err[int(0.5 * FS)]) < 0.2       # started 3 m/s off, settled within 0.5 s
    settled = d["t"] > 1.0
    rmse = np.sqrt(np.mean(err[settled] ** 2))
    assert rmse < 0.12, rmse
    # the open-loop model (integrated a_model) drifts by metres per second over the run
    open_loop = d["v"][0] + np.cumsum(d["a_model"]) / FS
    assert abs(open_loop[-1] - d["v"][-1]) > 10.0
    # the bias state learns the model's acceleration error (negated)
    late = d["t"] > 4.0
    assert np.sqrt(np.mean((xs[late, 1] + d["drag_error"][late]) ** 2)) < 0.35


def test_rejects_a_slipping_wheel(run):
    d, xs, _, outs = run
    err = np.abs(xs[:, 0] - d["v"])
    # through the wheelspin and lock-up spikes the speed estimate stays good ...
    for mask in (d["spin"], d["lock"]):
        assert err[mask].max() < 0.3, err[mask].max()
    # ... because the slipping wheel is gated out while the other is used
    assert outs[d["spin"], O_USED_R].mean() < 0.1
    assert outs[d["spin"], O_USED_F].mean() > 0.9
    assert outs[d["lock"], O_USED_F].mean() < 0.1
    assert outs[d["lock"], O_USED_R].mean() > 0.9
    # a plain average of the two wheel speeds would be far off during the spikes
    naive = 0.5 * (d["w_f"] * R_F + d["w_r"] * R_R)
    assert np.abs(naive - d["v"])[d["spin"]].max() > 3.0
    # and outside the spikes nearly all samples are accepted
    quiet = ~(d["spin"] | d["lock"]) & (d["t"] > 1.0)
    assert outs[quiet, O_USED_F].mean() > 0.99 and outs[quiet, O_USED_R].mean() > 0.99


def test_without_gating_the_spin_drags_the_speed(params):
    d = synthetic_run()
    no_gate = dataclasses.replace(params, gate_nis=1e12)
    xs, _, _ = run_numba(no_gate, d, d["v"][0])
    assert np.abs(xs[:, 0] - d["v"])[d["spin"]].max() > 0.3   # ten times the gated error


def test_relocks_after_a_persistent_offset(params):
    # the filter is told nothing of a 4 m/s step in the true speed (e.g. restart after a stop):
    # both wheels are rejected at first, then accepted again after max_reject_steps
    d = synthetic_run(spikes=False, duration_s=3.0)
    xs, _, outs = run_numba(params, d, d["v"][0] + 6.0)
    assert np.abs(xs[-800:, 0] - d["v"][-800:]).max() < 0.3


def test_filterpy_and_numba_agree(params):
    d = synthetic_run(seed=3, duration_s=5.0)
    n = len(d["t"])
    nb = WheelSpeedKF(params, speed_mps=d["v"][0] + 1.0)
    fp = FilterpyWheelSpeedKF(params, speed_mps=d["v"][0] + 1.0)
    worst = 0.0
    gated = 0
    for k in range(n):
        kf_, kr_ = d["model_kappa_f"][k], d["model_kappa_r"][k]
        args = (d["a_model"][k], d["w_f"][k], d["w_r"][k], R_F, R_R, kf_, kr_, 1.0, 0.998)
        a, b = nb.step(*args), fp.step(*args)
        assert a.used_front == b.used_front and a.used_rear == b.used_rear
        gated += (not a.used_rear) + (not a.used_front)
        for f in ("speed_mps", "accel_bias_mps2", "speed_sigma_mps", "innovation_front_mps",
                  "innovation_rear_mps", "innovation_var_front", "innovation_var_rear", "nis_joint"):
            worst = max(worst, abs(getattr(a, f) - getattr(b, f)))
    assert gated > 50           # the comparison covered rejected samples too
    assert worst < 1e-9, worst
    assert np.allclose(nb.P, fp.kf.P, atol=1e-12, rtol=0)


def test_slip_inflates_measurement_noise(params):
    from observer.estimator.wheel_speed_kf import measurement_variance
    base = measurement_variance(30.0, 0.0, 0.0, 0.1, params.k_slip, params.k_accel_rear, G)
    assert base == pytest.approx(0.01)
    assert measurement_variance(30.0, 0.1, 0.0, 0.1, params.k_slip, 0.0, G) > 10 * base
    assert measurement_variance(30.0, 0.0, -9.0, 0.1, 0.0, params.k_accel_front, G) > 5 * base


def test_config_error_names_key(tmp_path):
    from observer.config import ConfigError, config_path
    text = open(config_path("observer.yaml")).read().replace("sigma_rear_mps: 0.15", "sigma_rear_mps: -1")
    p = tmp_path / "obs.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match="wheel_speed_kf.sigma_rear_mps"):
        WheelSpeedKFParams.load(p)


def test_equals_the_thesis_predictor_equations(params):
    """The filter is the thesis's recursion (4.12), written in predict/update form:
    s_k = R + C P C^T, K_k = A P C^T s_k^-1, x_{k+1} = A x_k + B u_k + K_k (y_k - C x_k),
    P_{k+1} = A P A^T + Q - K_k C P A^T, with both wheels in one joint update (sequential scalar
    updates in the implementation)."""
    d = synthetic_run(seed=5, duration_s=3.0)
    p = dataclasses.replace(params, gate_nis=1e12)     # no gating in the textbook recursion
    n = len(d["t"])
    xs, _, _ = run_numba(p, d, d["v"][0] + 1.0)
    dt = p.dt_s
    A = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([dt, 0.0])
    Q = np.array([[p.q_accel_m2ps3 * dt + p.q_bias_m2ps5 * dt ** 3 / 3, p.q_bias_m2ps5 * dt ** 2 / 2],
                  [p.q_bias_m2ps5 * dt ** 2 / 2, p.q_bias_m2ps5 * dt]])
    from observer.estimator.wheel_speed_kf import measurement_variance
    # the thesis state x_k is the prediction x_{k|k-1}; start it where the implementation's first
    # predict lands
    x = A @ np.array([d["v"][0] + 1.0, 0.0]) + B * d["a_model"][0]
    P = A @ p.initial_covariance() @ A.T + Q
    worst = 0.0
    for k in range(n - 1):
        kf_, kr_ = d["model_kappa_f"][k], d["model_kappa_r"][k]
        a = d["a_model"][k]
        C = np.array([[1 + kf_, 0.0], [1 + kr_, 0.0]])
        R = np.diag([measurement_variance(x[0], kf_, a, p.sigma_front_mps, p.k_slip,
                                          p.k_accel_front if a < 0 else 0.0, p.gravity_mps2),
                     measurement_variance(x[0], kr_, a, p.sigma_rear_mps, p.k_slip, p.k_accel_rear,
                                          p.gravity_mps2)])
        y = np.array([d["w_f"][k] * R_F, d["w_r"][k] * R_R])
        s = R + C @ P @ C.T
        K = A @ P @ C.T @ np.linalg.inv(s)
        # input of the step k -> k+1 is the model's acceleration at k+1 (implementation order)
        x_next = A @ x + B * d["a_model"][k + 1] + K @ (y - C @ x)
        P = A @ P @ A.T + Q - K @ C @ P @ A.T
        # the implementation's filtered x_{k|k} maps to the thesis's x_{k+1} by one predict
        worst = max(worst, abs((A @ xs[k] + B * d["a_model"][k + 1])[0] - x_next[0]))
        x = x_next
    assert worst < 1e-9, worst


def pulse_channel(t, omega, n_pulses, tooth_err_rad, fs_fine=16000.0):
    """A pulse wheel-speed channel (6.6.5): edges where the wheel angle passes a bolt (with a fixed
    spacing error per bolt); at each tick the mean speed over the last period, held until the next
    edge. Independent of firmware_sim's sensor model on purpose."""
    tf = np.arange(t[0], t[-1], 1 / fs_fine)
    wf = np.interp(tf, t, omega)
    ang = np.concatenate([[0.0], np.cumsum(0.5 * (wf[1:] + wf[:-1]) / fs_fine)])
    pitch = 2 * np.pi / n_pulses
    k = np.arange(1, int(ang[-1] / pitch))
    edge_ang = k * pitch + tooth_err_rad[k % n_pulses]
    edges = np.interp(edge_ang, ang, tf)
    i = np.searchsorted(edges, t, side="right") - 1
    out = np.zeros_like(t)
    ok = i >= 1
    out[ok] = np.diff(edge_ang)[i[ok] - 1] / (edges[i[ok]] - edges[i[ok] - 1])
    return out


@pytest.fixture(scope="module")
def pulse_data():
    d = synthetic_run(seed=4, duration_s=12.0)
    rng = np.random.default_rng(104)
    for name, R, kap, N in (("w_f", R_F, d["kappa_f"], 6), ("w_r", R_R, d["kappa_r"], 4)):
        d[name] = pulse_channel(d["t"], d["v"] * (1 + kap) / R, N, rng.normal(0, np.radians(0.05), N))
    # the model's slips exact here, so that the comparison isolates the sensor handling
    d["model_kappa_f"] = np.where(d["a"] < 0, 0.02 * d["a"] / G, 0.0)
    d["model_kappa_r"] = np.where(d["a"] > 0, 0.03 * d["a"] / G, 0.01 * d["a"] / G)
    return d


def test_pulse_sensor_hold_and_lag(pulse_data):
    d = pulse_data
    full = WheelSpeedKFParams.load()
    assert (full.pulses_per_rev_front, full.pulses_per_rev_rear) == (6, 4)
    skip_only = dataclasses.replace(full, pulses_per_rev_front=0, pulses_per_rev_rear=0)
    rmse = {}
    for name, p in (("pulse", full), ("skip_only", skip_only), ("continuous", full.continuous())):
        xs, _, outs = run_numba(p, d, d["v"][0])
        m = d["t"] > 1.0
        rmse[name] = np.sqrt(np.mean((xs[m, 0] - d["v"][m]) ** 2))
        if name == "pulse":
            new = outs[:, O_NEW_F] > 0
            # a new sample only when the channel value changes; NIS only for those
            assert np.array_equal(new[1:], d["w_f"][1:] != d["w_f"][:-1])
            assert np.isnan(outs[~new, O_NIS_F]).all() and (outs[~new, O_USED_F] == 0).all()
    # counting a held value once and bringing it forward by half a pulse period both matter
    assert rmse["pulse"] < 0.03, rmse
    assert rmse["pulse"] < 0.6 * rmse["skip_only"] < 0.6 * rmse["continuous"], rmse


def test_filterpy_and_numba_agree_on_pulse_data(pulse_data):
    d = pulse_data
    p = WheelSpeedKFParams.load()
    nb, fp = WheelSpeedKF(p, d["v"][0]), FilterpyWheelSpeedKF(p, d["v"][0])
    worst, held, gated = 0.0, 0, 0
    for k in range(0, 4000):
        args = (d["a_model"][k], d["w_f"][k], d["w_r"][k], R_F, R_R, d["model_kappa_f"][k],
                d["model_kappa_r"][k])
        a, b = nb.step(*args), fp.step(*args)
        assert (a.used_front, a.used_rear, a.new_front, a.new_rear) == (b.used_front, b.used_rear,
                                                                        b.new_front, b.new_rear)
        held += (not a.new_front)
        gated += a.new_rear and not a.used_rear
        for f in ("speed_mps", "accel_bias_mps2", "speed_sigma_mps", "innovation_front_mps",
                  "innovation_rear_mps"):
            worst = max(worst, abs(getattr(a, f) - getattr(b, f)))
    assert held > 1000 and gated > 5
    assert worst < 1e-9, worst
