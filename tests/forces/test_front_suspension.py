"""Front fork: preload, top-out, bump rubber, stops, damper table (4.5.1)."""
import numpy as np
import pytest

from observer.config import ConfigError, ConfigNode
from observer.forces.front_suspension import (FrontSuspensionParams, fork_force_n, fork_sensor_mm_from_q1,
                                              q1_from_fork_sensor_mm)
from observer.forces.spring import spring_force_n, spring_stroke_for_force

SPRING = {"travel_m": 0.12, "rate_npm": 19000.0, "preload_m": 0.02, "topout_rate_npm": 40000.0,
          "topout_length_m": 0.008, "bump_rate_npm": 150000.0, "bump_progression_npm2": 1.0e7,
          "bump_onset_m": 0.105, "stop_rate_npm": 2.0e6}
DAMP = {"speed_mps": [-1.0, -0.1, 0.0, 0.1, 1.0], "force_n": [-500.0, -90.0, 0.0, 150.0, 700.0]}


def params(spring=None, damp=None):
    node = ConfigNode({"spring": dict(SPRING, **(spring or {})), "damping": dict(DAMP, **(damp or {}))},
                      "test.yaml")
    return FrontSuspensionParams.from_config(node)


def test_preload_force_outside_topout_and_bump():
    p = params()
    for s in (0.01, 0.05, 0.10):
        assert p.spring.force_n(s) == pytest.approx(19000.0 * (0.02 + s))
    # the preload force is there at the top-out boundary: k p + k s
    assert p.spring.force_n(0.008) == pytest.approx(19000 * 0.028)


def test_topout_spring_reduces_force_near_full_extension():
    p = params()
    assert p.spring.force_n(0.0) == pytest.approx(19000 * 0.02 - 40000 * 0.008)
    slope = (p.spring.force_n(0.004) - p.spring.force_n(0.002)) / 0.002
    assert slope == pytest.approx(19000 + 40000, rel=1e-9)


def test_bump_rubber_onset_changes_the_slope():
    p = params()
    below = (p.spring.force_n(0.104) - p.spring.force_n(0.100)) / 0.004
    assert below == pytest.approx(19000, rel=1e-9)
    b = 0.010
    assert p.spring.force_n(0.105 + b) - 19000 * (0.02 + 0.105 + b) == pytest.approx(150000 * b + 1e7 * b * b)
    # continuous at the onset
    assert p.spring.force_n(0.105 + 1e-9) == pytest.approx(p.spring.force_n(0.105 - 1e-9), abs=1e-3)


def test_hard_stops_beyond_travel():
    p = params()
    sp = p.spring_array
    assert spring_force_n(-0.001, sp) < spring_force_n(0.0, sp) - 1000.0      # 2 MN/m x 1 mm
    jump = spring_force_n(0.121, sp) - spring_force_n(0.119, sp)
    assert jump > 2.0e6 * 0.001


def test_spring_inverse_round_trip():
    sp = params().spring_array
    for s in (0.0, 0.003, 0.035, 0.11, 0.125):
        assert spring_stroke_for_force(spring_force_n(s, sp), sp) == pytest.approx(s, abs=1e-9)


def test_damping_interpolation_and_linear_extrapolation():
    p = params()
    f = lambda v: p.fork_force_n(0.12 - 0.05, v) - p.fork_force_n(0.12 - 0.05, 0.0)
    assert f(0.05) == pytest.approx(-75.0)                    # half-way 0 -> 150 N, opposing extension
    assert f(-0.55) == pytest.approx(295.0)                   # between -0.1 (-90) and -1 (-500)
    # beyond the table: last segment's slope (700 - 150) / 0.9 continues
    assert f(2.0) == pytest.approx(-(700.0 + 1.0 * 550.0 / 0.9))
    assert f(-2.0) == pytest.approx(500.0 + 1.0 * 410.0 / 0.9)


def test_fork_force_sign_and_coordinate():
    p = params()
    # q1 is extension from full compression: compressed fork (small q1) pushes harder
    assert p.fork_force_n(0.02, 0.0) > p.fork_force_n(0.08, 0.0) > 0
    assert fork_force_n(0.085, 0.0, p.spring_array, p.damping_speed_mps, p.damping_force_n) == \
        pytest.approx(19000 * (0.02 + 0.035))


def test_fork_sensor_round_trip():
    q1 = np.array([0.0, 0.04, 0.12])
    mm = fork_sensor_mm_from_q1(q1, 0.12)
    assert mm.tolist() == pytest.approx([120.0, 80.0, 0.0])
    assert q1_from_fork_sensor_mm(mm, 0.12) == pytest.approx(q1)


def test_bad_damping_table_is_named():
    with pytest.raises(ConfigError, match="damping.force_n"):
        params(damp={"force_n": [-500.0, -90.0, 10.0, 150.0, 700.0]})
    with pytest.raises(ConfigError, match="spring.topout_length_m"):
        params(spring={"topout_length_m": 0.2})
