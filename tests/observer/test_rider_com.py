"""Rider CoM offset from the accelerometers (eq. 4.11) and the surrogate fallback (4.6)."""
import math

import numpy as np
import pytest

from observer.estimator.rider_com import (
    FAIL_LOW_Z, FAIL_MISMATCH, FAIL_VIBRATION, RiderComEstimator, RiderComParams,
    rider_offset_eq_4_11, surrogate_accelerations)

G = 9.81
DT = 1 / 800
M_M, M_A = 270.0, 200.0     # bike + rider (thesis 4.7: 270 kg); body A (frame + rider), assumed


def test_eq_4_11_worked_example():
    # leaning right: contact line 70 mm right of the centre plane, CoM 0.55 m above it,
    # accelerometers a_y = -1.52, a_z = 13.9 m/s^2
    Ty, Z, ay, az = -0.070, 0.55, -1.52, 13.9
    y = Ty + Z * ay / az                        # eq. 4.8: combined CoM offset
    assert y == pytest.approx(-0.13014, abs=1e-5)
    assert rider_offset_eq_4_11(ay, az, Ty, Z, M_M, M_A) == pytest.approx(M_M / M_A * y)
    assert rider_offset_eq_4_11(ay, az, Ty, Z, M_M, M_A) == pytest.approx(-0.17569, abs=1e-5)


def test_eq_4_11_against_the_geometry_of_fig_4_15():
    # Build the scene: combined CoM at lateral offset Y, height Z above the wheelbase line W at Ty.
    # In a steady turn the resultant specific force runs from W through the CoM, with magnitude
    # a_r = g / cos(phi_c); the accelerometers see its components in the bike frame.
    for Y, Ty, Z, phi_c in ((-0.12, -0.07, 0.55, 0.9), (0.03, 0.06, 0.5, -0.7), (0.0, 0.0, 0.6, 0.0)):
        theta = math.atan2(Y - Ty, Z)
        a_r = G / math.cos(phi_c)
        ay, az = a_r * math.sin(theta), a_r * math.cos(theta)
        assert rider_offset_eq_4_11(ay, az, Ty, Z, M_M, M_A) == pytest.approx(M_M / M_A * Y, abs=1e-12)


def test_surrogate_channels():
    v, w, roll = 20.0, -0.5, 0.6
    ay, az = surrogate_accelerations(roll, v, w, 1.9, G)
    assert ay == pytest.approx(-1.9 * roll)            # a'_y = 1.9 q9, ISO sign (inside of the turn)
    a_r = G / math.cos(math.atan(v * w / G))
    assert az == pytest.approx(math.sqrt(a_r ** 2 - ay ** 2))
    assert az == pytest.approx(math.sqrt(G ** 2 + (v * w) ** 2 - ay ** 2))
    # upright, straight: a'_z = g
    assert surrogate_accelerations(0.0, 30.0, 0.0, 1.9, G) == (pytest.approx(0.0), pytest.approx(G))


def turn(n, seed=0, vibration=0.0, az_offset=0.0, rpm=12670.0):
    """Accelerometer samples in a steady right turn, close to the surrogate, plus disturbances."""
    rng = np.random.default_rng(seed)
    v, w, roll = 25.0, -0.45, 0.75
    ay_s, az_s = surrogate_accelerations(roll, v, w, 1.9, G)
    t = np.arange(n) * DT
    f = rpm / 60.0
    vib = vibration * (np.sin(2 * np.pi * f * t) + 1.3 * np.sin(np.pi * f * t))  # fundamental + half order
    ay = ay_s + 0.3 * rng.normal(size=n) + vib
    az = az_s + az_offset + 0.5 * rng.normal(size=n) + 1.5 * vib
    return v, w, roll, ay, az


def run_estimator(est, v, w, roll, ay, az, Ty=-0.07, Z=0.55):
    return [est.step(ay[k], az[k], roll, v, w, Ty, Z) for k in range(len(ay))]


@pytest.fixture()
def est():
    # the thesis's surrogate gain (configs/observer.yaml sets 0 for the simulated rider, who does not hang off)
    import dataclasses
    params = dataclasses.replace(RiderComParams.load(), surrogate_ay_gain_mps2_per_rad=1.9)
    return RiderComEstimator(params, M_M, M_A, DT)


def test_good_accelerometers_are_used(est):
    v, w, roll, ay, az = turn(3200)
    res = run_estimator(est, v, w, roll, ay, az)
    hold = est.params.hold_s
    # starts on the surrogate, trusts the accelerometers after hold_s of passing every test
    assert res[10].used_surrogate
    assert not res[-1].used_surrogate and res[-1].fail_bits == 0
    first_used = next(k for k, r in enumerate(res) if not r.used_surrogate)
    assert first_used * DT >= hold
    # the estimate uses the low-passed measured accelerations in eq. 4.11
    r = res[-1]
    assert r.offset_y_m == pytest.approx(rider_offset_eq_4_11(r.ay_used_mps2, r.az_used_mps2, -0.07, 0.55, M_M, M_A))
    assert r.offset_y_m < 0           # rider hangs off to the inside (right) of a right turn


def test_engine_vibration_triggers_the_surrogate(est):
    v, w, roll, ay, az = turn(3200)
    run_estimator(est, v, w, roll, ay, az)
    assert est.usability.usable
    v, w, roll, ay, az = turn(800, seed=1, vibration=4.0)
    res = run_estimator(est, v, w, roll, ay, az)
    assert res[-1].used_surrogate and res[-1].fail_bits & FAIL_VIBRATION
    ay_s, az_s = surrogate_accelerations(roll, v, w, 1.9, G)
    assert res[-1].ay_used_mps2 == pytest.approx(ay_s) and res[-1].az_used_mps2 == pytest.approx(az_s)


def test_low_frequency_z_error_triggers_the_surrogate(est):
    # the thesis's symptom: a_z unrealistically low for long periods (bracket resonance)
    v, w, roll, ay, az = turn(3200)
    run_estimator(est, v, w, roll, ay, az)
    assert est.usability.usable
    v, w, roll, ay, az = turn(4000, seed=2, az_offset=-6.0)
    res = run_estimator(est, v, w, roll, ay, az)
    assert res[-1].used_surrogate and res[-1].fail_bits & (FAIL_MISMATCH | FAIL_LOW_Z)


def test_recovery_needs_hold_time(est):
    v, w, roll, ay, az = turn(800, vibration=4.0)
    run_estimator(est, v, w, roll, ay, az)
    assert not est.usability.usable
    v, w, roll, ay, az = turn(4000, seed=3)
    res = run_estimator(est, v, w, roll, ay, az)
    back = next(k for k, r in enumerate(res) if not r.used_surrogate)
    last_fail = max(k for k, r in enumerate(res[:back]) if r.fail_bits)
    assert (back - last_fail) * DT == pytest.approx(est.params.hold_s, abs=2 * DT)


def test_mass_check():
    with pytest.raises(ValueError):
        RiderComEstimator(RiderComParams.load(), 200.0, 270.0, DT)


def test_wheelbase_line_offset_from_profiles():
    from observer.estimator.rider_com import wheelbase_line_offset_m
    from observer.config import config_path
    from observer.tyre.profile import TyreProfile
    f = TyreProfile.from_tir(config_path("tyres", "dunlop_d211_front_tuned.tir"))
    r = TyreProfile.from_tir(config_path("tyres", "dunlop_d211_rear_tuned.tir"))
    g = math.radians(45)
    yf, yr = f.contact(g)[0], r.contact(g)[0]
    assert yf < 0 and yr < yf                     # leaning right: contacts to the right; rear wider
    ty = wheelbase_line_offset_m(yf, yr, 0.45)
    assert yr < ty < yf
    assert ty == pytest.approx(yr + 0.45 * (yf - yr))
