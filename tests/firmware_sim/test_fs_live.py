"""--live: the logger's frames on a python-can virtual bus, driven by the replay test double."""
import can
import numpy as np
import pytest

from test_fs_runner import ReplayDouble
from firmware_sim.effects import parse_effects
from firmware_sim.live import run_live
from firmware_sim.scenarios import ScenarioRider
from firmware_sim.track import load_track
from observer.io.decode import decode_messages


def _receive_all(bus):
    out = []
    while True:
        m = bus.recv(timeout=0.0)
        if m is None:
            return out
        out.append(m)


def test_live_frames_decode_to_the_logged_samples():
    track = load_track("nutts_like")
    tx = can.Bus(interface="virtual", channel="fs_live_1", preserve_timestamps=True)
    rx = can.Bus(interface="virtual", channel="fs_live_1", preserve_timestamps=True)
    try:
        stats, measured = run_live(ReplayDouble(2.0), ScenarioRider("steady_turn"), track, tx,
                                   effects=parse_effects(["gyro_bias:axis=z,radps=0.01"]), seed=1,
                                   duration_s=1.0, chunk_s=0.05, paced=False, collect=True)
        msgs = _receive_all(rx)
    finally:
        tx.shutdown()
        rx.shutdown()
    assert stats.ticks_sent == len(measured["t_s"]) == 800 and stats.send_errors == 0
    assert stats.frames_sent == len(msgs)
    cols, counters, skip = decode_messages(msgs)
    n = len(cols["t_s"])
    assert n >= 700
    tail = slice(len(measured["t_s"]) - n, None)
    np.testing.assert_allclose(cols["t_s"], measured["t_s"][tail], atol=1e-5)
    for name, step in (("az_mps2", 0.0025), ("wz_radps", 0.0002), ("fork_mm", 150 / 65535),
                       ("rpm", 0.25), ("gps_lat_deg", 1e-7)):
        np.testing.assert_allclose(cols[name], measured[name][tail], atol=step / 2 + 1e-9, err_msg=name)


def test_live_is_paced_in_real_time():
    track = load_track("nutts_like")
    bus = can.Bus(interface="virtual", channel="fs_live_2")
    try:
        stats, _ = run_live(ReplayDouble(1.0), ScenarioRider("steady_turn"), track, bus, effects=[], seed=0,
                            duration_s=0.3, chunk_s=0.05, paced=True)
    finally:
        bus.shutdown()
    assert stats.sim_s == pytest.approx(0.3, abs=0.01)
    assert stats.wall_s >= 0.3 - 2 / 800          # never ahead of real time
