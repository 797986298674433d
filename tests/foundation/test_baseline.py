"""KinematicObserver baseline: real kinematics on a consistent synthetic ride."""
from __future__ import annotations

import math

import numpy as np
import pytest

from observer.api import ESTIMATE_NAMES, ObserverCore, Sample, make_core
from observer.baseline import KinematicObserver
from observer.io.synthetic import synthetic_log


def _samples(cols, channels):
    idx = channels.index
    mat = np.column_stack([cols[n] for n in channels.names])
    fresh = np.ones(len(channels), dtype=bool)
    for i, t in enumerate(cols["t_s"]):
        yield Sample(float(t), i, mat[i], fresh, 0, idx)


def test_factory_and_protocol():
    core = make_core("kinematic")
    assert isinstance(core, KinematicObserver) and isinstance(core, ObserverCore)
    with pytest.raises(ValueError, match="unknown observer core 'nope'"):
        make_core("nope")


def test_speed_roll_slip_and_heading(channels):
    cols = synthetic_log(12.0, seed=0, noise=False)
    core = KinematicObserver.from_config()
    out = [core.step(s) for s in _samples(cols, channels)]
    assert set(ESTIMATE_NAMES) <= set(out[0])
    v_true = cols["wheel_front_radps"] * 0.291
    speed = np.array([o["speed_mps"] for o in out])
    np.testing.assert_allclose(speed, v_true, rtol=1e-12)
    # roll: steady-turn roll of the synthetic ride is atan(-v psi_dot / g) (right turn -> roll > 0)
    tau = cols["t_s"] - cols["t_s"][0]
    v = 22.0 + 8.0 * np.sin(2 * np.pi * tau / 8.0)
    roll_true = np.arctan(-v * -0.45 * np.sin(2 * np.pi * tau / 6.0) / 9.81)
    roll = np.array([o["roll_rad"] for o in out])
    settled = slice(800 * 3, None)
    err = np.max(np.abs(roll[settled] - roll_true[settled]))
    assert err < math.radians(2.0), math.degrees(err)
    assert roll[800 * 1] > 0.1                 # first turn is to the right: leaning right, roll > 0
    # rear slip ratio from wheel speeds (synthetic kappa_r = clip(0.004 dv, 0, 0.05))
    kr = np.array([o["slip_ratio_rear"] for o in out])
    kappa_true = (cols["wheel_rear_radps"] * 0.305 - v_true) / v_true
    np.testing.assert_allclose(kr, kappa_true, atol=1e-12)
    kf = np.array([o["slip_ratio_front"] for o in out])
    np.testing.assert_allclose(kf, 0.0, atol=1e-12)   # front is the reference (no front lock here)
    # heading integrates the world yaw rate; forces are not estimated by this baseline
    yaw = np.array([o["yaw_rad"] for o in out])
    yaw_true = np.cumsum(-0.45 * np.sin(2 * np.pi * tau / 6.0)) / 800
    assert np.max(np.abs(yaw - yaw_true)) < 0.02
    assert all(math.isnan(o["fz_front_n"]) for o in out[:10])
    assert out[-1]["abs_front_factor"] == 1.0 and out[-1]["tc_torque_reduction_nm"] == 0.0


def test_lost_ticks_advance_time(channels):
    cols = synthetic_log(0.1, seed=0, noise=False)
    core = KinematicObserver.from_config()
    samples = list(_samples(cols, channels))
    a = core.step(samples[0])
    b = core.step(samples[10])                # 9 ticks lost
    assert b["x_m"] == pytest.approx(a["x_m"] + 10 / 800 * b["speed_mps"], rel=1e-3)


def test_front_lock_under_braking_shows_negative_front_slip(channels):
    cols = synthetic_log(0.05, seed=0, noise=False)
    n = len(cols["t_s"])
    cols["brake_front_bar"] = np.full(n, 40.0)
    cols["wheel_rear_radps"] = np.full(n, 20.0 / 0.305)          # 20 m/s
    cols["wheel_front_radps"] = np.full(n, 0.7 * 20.0 / 0.291)    # front at 70 %: locking
    core = KinematicObserver.from_config()
    out = [core.step(s) for s in _samples(cols, channels)][-1]
    assert out["speed_mps"] == pytest.approx(20.0)
    assert out["slip_ratio_front"] == pytest.approx(-0.3) and out["slip_ratio_rear"] == pytest.approx(0.0, abs=1e-12)
