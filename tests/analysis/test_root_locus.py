"""Modes of the CBR600RR against thesis 7.8 (issue 5 item 4f), within 35 %."""
import pytest

from observer.analysis import root_locus as rl
from observer.config import config_path

BIKE = str(config_path("bikes", "cbr600rr.yaml"))


@pytest.fixture(scope="module")
def upright():
    return {m["speed_mps"]: m for m in rl.sweep(BIKE, [20.0, 60.0])}


def test_wheel_hop_and_suspension_within_35pct(upright):
    m = upright[20.0]
    assert abs(m["frequency_hz"]["wheel_hop"] - 17.4) <= 0.35 * 17.4
    assert abs(m["frequency_hz"]["suspension"] - 2.7) <= 0.35 * 2.7


def test_weave_rises_with_speed_to_thesis_60mps(upright):
    f20, f60 = upright[20.0]["frequency_hz"]["weave"], upright[60.0]["frequency_hz"]["weave"]
    assert f60 > f20
    assert abs(f60 - 5.2) <= 0.35 * 5.2
    assert 0.0 < upright[60.0]["damping_ratio"]["weave"] < upright[20.0]["damping_ratio"]["weave"]


def test_all_named_modes_stable_upright(upright):
    for m in upright.values():
        for n in ("wobble", "weave", "wheel_hop", "suspension"):
            assert m["named"][n][0] < 0, (m["speed_mps"], n)


@pytest.mark.xfail(strict=True, reason="known difference: wobble 15-18 Hz vs the thesis's 8.7-8.9 Hz; it is the "
                   "steering assembly against the front tyre's lateral carcass spring (f ~ sqrt(C_y): "
                   "LATERAL_STIFFNESS x0.4 -> 9.2-13.9 Hz), an estimate the thesis does not give (.tir)")
def test_wobble_within_35pct(upright):
    assert abs(upright[20.0]["frequency_hz"]["wobble"] - 8.8) <= 0.35 * 8.8
