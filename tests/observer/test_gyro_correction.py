"""Rate-gyro steering correction (4.12, Fig. 4.36): gains, signs, vibration filtering, roll channel."""
import math

import numpy as np
import pytest

from observer.config import ConfigError, config_path, load_yaml
from observer.estimator.gyro_correction import (
    SteeringCorrection, roll_reference_rad, steering_correction_step, yaw_rate_from_gyros)
from observer.estimator.output_matrix import frame_rates_at_imu

DT = 1 / 800


def make(**kw):
    args = dict(g1=20.0, g2=5.0, g3=5.0, k_roll=30.0, lowpass_tau_s=0.01, max_torque_nm=40.0, dt_s=DT)
    args.update(kw)
    return SteeringCorrection(**args)


def test_gain_order_enforced():
    with pytest.raises(ValueError, match="g1 > g2"):
        make(g2=25.0)
    node = load_yaml(config_path("observer.yaml")).child("steering_correction")
    node.data = dict(node.data, g3_nm_s_per_rad=node.number("g1_nm_s_per_rad") + 10.0)
    with pytest.raises(ConfigError, match="steering_correction.g3_nm_s_per_rad"):
        SteeringCorrection.from_config(node, DT)
    s = SteeringCorrection.load()
    assert s.gains[0] > s.gains[1] and s.gains[0] > s.gains[2]


def test_roll_rate_error_steers_left():
    s = make()
    # the real bike rolls right faster than the model: counter-steer left (positive torque)
    assert s.step([0.1, 0, 0], [0, 0, 0], 0.0) == pytest.approx(2.0)
    assert s.error[0] == pytest.approx(0.1)


@pytest.mark.parametrize("roll", [0.6, -0.6])
def test_yaw_error_counter_steers_for_either_lean(roll):
    # the real bike turns left faster than the model (e_psi > 0): lean further left -> T < 0
    s = make(k_roll=0.0)
    e_psi = 0.05
    w_err = frame_rates_at_imu(roll, 0.0, 0.0, e_psi, 0.0)
    for _ in range(400):                       # low-pass settled
        t = s.step(w_err, [0, 0, 0], roll)
    assert t < 0
    assert t == pytest.approx(-(5.0 * math.cos(roll) + 5.0 * math.sin(roll) ** 2) * e_psi, rel=1e-6)


def test_engine_vibration_attenuated():
    s = make(k_roll=0.0)
    f = 211.2                                   # 12,670 rpm (4.6)
    t = np.arange(1600) * DT
    e_z = 0.5 * np.sin(2 * np.pi * f * t)
    out = np.array([s.step([0, 0, e], [0, 0, 0], 0.0) for e in e_z])
    assert np.abs(out[800:]).max() < 0.1 * 5.0 * 0.5


def test_saturation_and_roll_channel():
    s = make()
    assert s.step([10.0, 0, 0], [0, 0, 0], 0.0) == 40.0
    s = make()
    assert s.step([0, 0, 0], [0, 0, 0], 0.1, roll_ref_rad=0.2) == pytest.approx(3.0)
    assert s.step([0, 0, 0], [0, 0, 0], 0.1) == 0.0       # no roll reference -> no roll term


def test_closed_loop_roll_tracking_on_a_toy_plant():
    # model roll responds to steering torque like a double integrator with counter-steer sign
    # (positive torque -> roll acceleration to the right): phi'' = k_t T. The correction makes the
    # model follow the real bike's roll rate (gyro) and roll reference; with the sign reversed it
    # runs away.
    def simulate(sign):
        s = make()
        s.gains[:4] *= sign
        phi = dphi = 0.0
        k_t = 0.5
        errs = []
        for k in range(8000):
            t = k * DT
            phi_true, dphi_true = 0.6 * math.sin(0.8 * t), 0.48 * math.cos(0.8 * t)
            T = s.step([dphi_true, 0, 0], [dphi, 0, 0], phi, roll_ref_rad=phi_true)
            dphi += k_t * T * DT
            phi += dphi * DT
            errs.append(phi - phi_true)
        return np.abs(errs[4000:]).max()
    # a PD correction without feed-forward lags by ~ phi_true'' / (k_t k_roll) = 0.026 rad
    assert simulate(+1.0) < 0.035
    assert simulate(-1.0) > 0.3


def test_roll_reference_and_yaw_rate():
    g = 9.81
    v, roll = 20.0, 0.5
    psi = -g * math.tan(roll) / v               # right turn, roll > 0, yaw rate < 0
    assert roll_reference_rad(v, psi, g, 0.0, 1.0) == pytest.approx(roll)
    # bike leaning more than the resultant: a_y > 0 (Fig. 4.15)
    assert roll_reference_rad(v, psi, g, 1.0, 12.0) == pytest.approx(roll + math.atan(1 / 12))
    w = frame_rates_at_imu(roll, 0.0, 0.0, psi, 0.0)
    assert yaw_rate_from_gyros(w[1], w[2], roll) == pytest.approx(psi)
    assert steering_correction_step(np.zeros(2), np.array([1.0, 0, 0, 0, 1.0, 100.0]), 0, 0, 0, 0, np.nan) == 0
