"""TC and ABS (thesis 4.13): the worked ABS case, hysteresis, the wheelie gate, TC target vs roll."""
import math

import numpy as np
import pytest

from observer.config import ConfigError, config_path, load_yaml
from observer.control.abs import AntiLockBrake, abs_factor
from observer.control.crash_avoidance import CrashAvoidance
from observer.control.slip import slip_ratio
from observer.control.tc import TractionControl, tc_slip_target, tc_torque_reduction


def test_thesis_worked_abs_case():
    # 4.13.2: axle 100 m/s, tyre circumference 90 m/s -> slip -0.1; target -0.05, Kabs 2.0 -> 0.9
    r = 0.3
    kappa = slip_ratio(90.0 / r, r, 100.0, 3.0)
    assert kappa == pytest.approx(-0.1, abs=1e-12)
    assert abs_factor(kappa, -0.05, 2.0, 0.0) == pytest.approx(0.9, abs=1e-12)
    kappa2 = slip_ratio(80.0 / r, r, 100.0, 3.0)
    assert kappa2 == pytest.approx(-0.2, abs=1e-12)
    assert abs_factor(kappa2, -0.05, 2.0, 0.0) == pytest.approx(0.7, abs=1e-12)
    # the stateful class gives the same on its activating step (normal target)
    for k, f in ((-0.1, 0.9), (-0.2, 0.7)):
        a = AntiLockBrake(-0.05, -0.03, 2.0)
        assert a.step(k) == pytest.approx(f, abs=1e-12)
        assert a.active


def test_abs_hysteresis_stricter_target_until_recovered():
    a = AntiLockBrake(slip_target=-0.05, strict_slip_target=-0.03, kabs=2.0)
    # inside the normal target: inactive
    assert a.step(-0.04) == 1.0 and not a.active
    # passes -0.05: active; this step still against the normal target
    assert a.step(-0.06) == pytest.approx(1 + 2 * (-0.06 + 0.05)) and a.active
    # -0.04 would be fine for an inactive ABS, but after activation the strict target applies
    assert a.step(-0.04) == pytest.approx(1 + 2 * (-0.04 + 0.03)) and a.active
    assert a.target == -0.03
    # recovered past the strict target: back to normal, factor 1
    assert a.step(-0.029) == 1.0 and not a.active
    # and -0.04 no longer activates
    assert a.step(-0.04) == 1.0 and not a.active


def test_abs_only_negative_slip_and_factor_bounds():
    a = AntiLockBrake(-0.05, -0.03, 2.0, min_factor=0.1)
    assert a.step(0.3) == 1.0
    assert a.step(-0.9) == pytest.approx(0.1)     # clipped at min_factor
    assert abs_factor(-1.0, -0.05, 2.0, 0.0) == 0.0


def test_abs_disabled_near_full_fork_extension():
    ca = CrashAvoidance.from_config()
    full = load_yaml(config_path("tc_abs.yaml")).child("abs").child("front").child("wheel_lift_disable")
    q1_full, margin = full.number("full_extension_m"), full.number("margin_m")
    r = 0.3
    # front wheel under-rotating by 20 % with the fork near full extension (wheelie): no ABS
    out = ca.step(0.8 * 20 / r, 20 / r, r, r, 20.0, 20.0, 0.0, q1_full - 0.5 * margin)
    assert out.slip_ratio_front == pytest.approx(-0.2)
    assert out.abs_front_factor == 1.0 and ca.abs_front.disabled and not ca.abs_front.active
    # same slip with the fork compressed (braking): ABS acts
    out = ca.step(0.8 * 20 / r, 20 / r, r, r, 20.0, 20.0, 0.0, q1_full - 0.04)
    assert out.abs_front_factor < 1.0 and ca.abs_front.active
    # wheelie while active clears the state
    ca.step(0.8 * 20 / r, 20 / r, r, r, 20.0, 20.0, 0.0, q1_full)
    assert not ca.abs_front.active


def test_tc_target_falls_with_roll_and_is_symmetric():
    tc = TractionControl.from_config(load_yaml(config_path("tc_abs.yaml")).child("traction_control"))
    rolls = np.radians(np.linspace(0, 60, 13))
    targets = [tc_slip_target(r, tc.roll_table_rad, tc.slip_target_table) for r in rolls]
    assert np.all(np.diff(targets) <= 0) and targets[0] > targets[-1] > 0
    for r in rolls:
        assert tc_slip_target(-r, tc.roll_table_rad, tc.slip_target_table) == tc_slip_target(
            r, tc.roll_table_rad, tc.slip_target_table)


def test_tc_torque_reduction_formula():
    roll_tab = np.radians([0.0, 50.0])
    tgt_tab = np.array([0.10, 0.05])
    tc = TractionControl(roll_tab, tgt_tab, ktc_nm=1000.0)
    assert tc.step(0.08, 0.0) == 0.0 and not tc.active           # below target: no intervention
    assert tc.step(0.15, 0.0) == pytest.approx(1000.0 * 0.05)
    assert tc.step(0.15, math.radians(-25.0)) == pytest.approx(1000.0 * (0.15 - 0.075))  # |roll|
    assert tc.step(0.15, math.radians(80.0)) == pytest.approx(1000.0 * 0.10)  # held past the table
    assert tc_torque_reduction(0.15, 0.0, roll_tab, tgt_tab, 1000.0) == pytest.approx(50.0)
    # the reduction removes drive torque but never brakes
    assert TractionControl.apply(30.0, 50.0) == 0.0
    assert TractionControl.apply(300.0, 50.0) == 250.0
    assert TractionControl.apply(-20.0, 50.0) == -20.0


def test_slip_is_relative_to_axle_speed_not_wheel_ratio():
    # front wheel locked under braking, rear rolling: a wheel-speed ratio would call the rear
    # wheel spinning; against the axle speed the rear is at zero slip
    r = 0.3
    assert slip_ratio(20 / r, r, 20.0, 3.0) == pytest.approx(0.0)
    assert slip_ratio(0.0, r, 20.0, 3.0) == pytest.approx(-1.0)
    assert slip_ratio(10.0, r, 1.0, 3.0) == 0.0                 # below the minimum speed


def test_tc_in_the_crash_avoidance_loop_reduces_torque_on_wheelspin():
    ca = CrashAvoidance.from_config()
    r = 0.31
    out = ca.step(30 / 0.3, 1.3 * 30 / r, 0.3, r, 30.0, 30.0, math.radians(40), 0.07)
    assert out.slip_ratio_rear == pytest.approx(0.3)
    assert out.tc_torque_reduction_nm > 0 and ca.tc.active
    assert out.abs_rear_factor == 1.0 and out.abs_front_factor == 1.0
    from observer.api import ESTIMATE_NAMES
    assert set(out.as_estimates()) <= set(ESTIMATE_NAMES)


def test_bad_config_names_key(tmp_path):
    p = tmp_path / "tc.yaml"
    p.write_text(open(config_path("tc_abs.yaml")).read().replace("strict_slip_target: -0.03",
                                                                 "strict_slip_target: -0.08", 1))
    with pytest.raises(ConfigError, match="abs.front.strict_slip_target"):
        CrashAvoidance.from_config(p)
    p.write_text(open(config_path("tc_abs.yaml")).read().replace("slip_target: [0.12,", "slip_target: [0.12, 0.1,"))
    with pytest.raises(ConfigError, match="traction_control.slip_target"):
        CrashAvoidance.from_config(p)


from hypothesis import given, settings, strategies as st


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=1, max_size=40),
       st.floats(-0.2, -0.01), st.floats(0.0, 1.0), st.floats(0.1, 10.0), st.floats(0.0, 0.9))
def test_abs_factor_properties(slips, target, strict_frac, kabs, min_factor):
    strict = target * (1 - strict_frac) if strict_frac < 1 else target * 0.01
    strict = min(strict, -1e-6)
    a = AntiLockBrake(target, strict, kabs, min_factor)
    for s in slips:
        f = a.step(s)
        assert min_factor <= f <= 1.0
        if s >= strict:                       # never modulates a wheel inside the strict target
            assert f == 1.0 and not a.active
    # monotone: more under-rotation never gives more brake torque
    f = [abs_factor(s, target, kabs, min_factor) for s in sorted(slips)]
    assert all(x <= y + 1e-15 for x, y in zip(f, f[1:]))


def test_rolling_radius_from_the_thesis_profile():
    from observer.control.slip import rolling_radius_m
    from observer.tyre.profile import TyreProfile
    prof = TyreProfile.from_tir(config_path("tyres", "dunlop_d211_rear_tuned.tir"))
    c = prof.to_vector()
    r0 = rolling_radius_m(c, 0.0, 0.0)
    assert r0 == pytest.approx(prof.contact(0.0)[1])
    assert 0.30 < r0 < 0.33                          # thesis rear unloaded radius 320.4 mm
    # leaning, the contact moves to the narrower shoulder: smaller rolling radius, and deflection
    # along the road normal shortens it by d cos(gamma)
    r50 = rolling_radius_m(c, math.radians(50), 0.0)
    assert r50 < r0
    assert rolling_radius_m(c, math.radians(50), 0.01) == pytest.approx(r50 - 0.01 * math.cos(math.radians(50)))
    assert rolling_radius_m(c, -0.5, 0.0) == pytest.approx(rolling_radius_m(c, 0.5, 0.0))


def test_nan_input_never_intervenes():
    nan = float("nan")
    tc = TractionControl(np.radians([0.0, 50.0]), np.array([0.1, 0.05]), 1000.0)
    assert tc.step(nan, 0.3) == 0.0 and tc.step(0.3, nan) == 0.0 and not tc.active
    a = AntiLockBrake(-0.05, -0.03, 2.0)
    assert a.step(nan) == 1.0
    a.step(-0.2)
    assert a.step(nan) == 1.0
