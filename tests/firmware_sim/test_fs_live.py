"""--live: the logger's frames on a python-can virtual bus, driven by the replay test double.

No test asserts wall-clock speed: the paced tests check the schedule's bookkeeping (never early,
lateness = send time - (t0 + t_k), every tick sent once in order) and that a stall longer than the
look-ahead is counted (its lateness is at least the stall minus the lead, whatever the machine)."""
import threading
import time

import can
import numpy as np
import pytest

from test_fs_runner import ReplayDouble
from firmware_sim.effects import parse_effects
from firmware_sim.live import TICK_PERIOD_S, run_live, tick_lateness_from_frames
from firmware_sim.scenarios import ScenarioRider
from firmware_sim.simulate import run_simulation
from firmware_sim.track import load_track
from observer.io.decode import decode_messages


class StallingDouble(ReplayDouble):
    """The replay double, but step ``stall_at`` (1600 Hz index) takes ``stall_s`` of wall time (a
    plant that falls behind), or raises (a plant that fails)."""

    def __init__(self, duration_s, stall_at, stall_s=0.0, fail=False):
        super().__init__(duration_s)
        self.stall_at, self.stall_s, self.fail = stall_at, stall_s, fail

    def step(self, cmd):
        if self.i == self.stall_at:
            if self.fail:
                raise FloatingPointError("plant diverged (test)")
            time.sleep(self.stall_s)
        super().step(cmd)


def _receive_all(bus):
    out = []
    while True:
        m = bus.recv(timeout=0.0)
        if m is None:
            return out
        out.append(m)


def _buses(name, preserve=True):
    return (can.Bus(interface="virtual", channel=name, preserve_timestamps=preserve),
            can.Bus(interface="virtual", channel=name, preserve_timestamps=preserve))


@pytest.mark.parametrize("producer", ["process", "thread"])
def test_live_frames_decode_to_the_logged_samples(producer):
    track = load_track("nutts_like")
    tx, rx = _buses(f"fs_live_1_{producer}")
    try:
        stats, measured = run_live(ReplayDouble(2.0), ScenarioRider("steady_turn"), track, tx,
                                   effects=parse_effects(["gyro_bias:axis=z,radps=0.01"]), seed=1,
                                   duration_s=1.0, chunk_s=0.05, paced=False, collect=True, producer=producer)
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


def test_live_samples_are_bit_identical_to_the_batch_run():
    """The producer's streaming logger (chunks of 20 ms, in a forked process) gives the batch run's
    samples exactly."""
    track = load_track("nutts_like")
    effects = parse_effects(["gyro_bias:axis=z,radps=0.01", "channel_delay:channel=rpm,s=0.013"])
    batch = run_simulation(ReplayDouble(2.0), ScenarioRider("steady_turn"), track, effects=effects, seed=4,
                           scenario="steady_turn", max_duration_s=1.0 - 1 / 1600).measured
    bus = can.Bus(interface="virtual", channel="fs_live_bit")
    try:
        _, live = run_live(ReplayDouble(2.0), ScenarioRider("steady_turn"), track, bus, effects=effects, seed=4,
                           duration_s=1.0, paced=False, collect=True)
    finally:
        bus.shutdown()
    assert set(live) == set(batch) and len(live["t_s"]) == len(batch["t_s"]) == 800
    for c in batch:
        np.testing.assert_array_equal(live[c], batch[c], err_msg=c)


def test_live_is_paced_against_one_fixed_start():
    track = load_track("nutts_like")
    tx, rx = _buses("fs_live_2", preserve=False)          # the receiver sees the send times
    try:
        stats, _ = run_live(ReplayDouble(1.0), ScenarioRider("steady_turn"), track, tx, effects=[], seed=0,
                            duration_s=0.3, paced=True, lead_s=0.1)
        msgs = _receive_all(rx)
    finally:
        tx.shutdown()
        rx.shutdown()
    assert stats.sim_s == pytest.approx(0.3, abs=0.01)
    assert stats.ticks_sent == 240 and len(stats.lag_s) == 240
    assert stats.wall_s >= 0.3 - 2 / 800                   # never ahead of real time
    assert np.all(stats.lag_s >= 0.0)                      # no tick before t0 + t_k
    assert stats.late_ticks == int(np.count_nonzero(stats.lag_s > stats.late_after_s))
    assert stats.max_lag_s == pytest.approx(stats.lag_s.max())
    view = tick_lateness_from_frames(msgs, stats.start_wall_s)
    np.testing.assert_allclose(view["t_s"], (np.arange(240) + 0.5) * TICK_PERIOD_S, atol=1e-5)
    # the receiver's lateness (tick frame's send stamp) is the sender's (burst handed over) or less
    assert np.all(view["lag_s"] >= -1e-3) and np.all(view["lag_s"] <= stats.lag_s + 1e-3)
    assert "late ticks" in stats.summary() and "underruns" in stats.summary()


@pytest.mark.parametrize("producer", ["process", "thread"])
def test_a_stall_longer_than_the_lead_is_counted_not_dropped(producer):
    """The plant stalls 0.35 s at t = 0.25 s and may run at most 0.1 s (5 chunks) ahead of the sender:
    when the stalled chunk is ready, its ticks were due at least 0.35 - 0.1 - 2 chunks = 0.21 s before
    (on any machine: a slower sender only makes them later). The sender runs dry (underrun), those
    ticks are counted late, all ticks are sent once and in order with their own logger time, and
    the summary warns."""
    track = load_track("nutts_like")
    tx, rx = _buses(f"fs_live_3_{producer}", preserve=False)
    try:
        stats, measured = run_live(StallingDouble(1.0, stall_at=400, stall_s=0.35), ScenarioRider("steady_turn"),
                                   track, tx, effects=[], seed=0, duration_s=0.5, paced=True, lead_s=0.1,
                                   max_ahead_s=0.1, collect=True, producer=producer)
        msgs = _receive_all(rx)
    finally:
        tx.shutdown()
        rx.shutdown()
    assert stats.ticks_sent == 400 and len(measured["t_s"]) == 400
    view = tick_lateness_from_frames(msgs, stats.start_wall_s)
    np.testing.assert_allclose(view["t_s"], (np.arange(400) + 0.5) * TICK_PERIOD_S, atol=1e-5)   # none dropped
    assert stats.underruns >= 1 and stats.underrun_ticks >= 1
    assert stats.max_lag_s >= 0.15
    assert stats.late_ticks >= 1 and stats.late_ticks == int(np.count_nonzero(stats.lag_s > stats.late_after_s))
    assert not stats.kept_real_time and "WARNING" in stats.summary()
    assert np.all(view["lag_s"] >= -1e-3)


def test_producer_failure_is_raised_and_stop_event_stops():
    track = load_track("nutts_like")
    bus = can.Bus(interface="virtual", channel="fs_live_4")
    try:
        with pytest.raises(RuntimeError, match="plant diverged"):
            run_live(StallingDouble(1.0, stall_at=100, fail=True), ScenarioRider("steady_turn"), track, bus,
                     effects=[], seed=0, duration_s=0.5, paced=False)
        stop = threading.Event()
        plant = ReplayDouble(3.0)
        threading.Timer(0.3, stop.set).start()
        stats, _ = run_live(plant, ScenarioRider("steady_turn"), track, bus, effects=[], seed=0,
                            duration_s=3.0, paced=True, lead_s=0.05, stop_event=stop)
    finally:
        bus.shutdown()
    assert stats.ticks_sent < 2400            # stopped: paced, 3 s of ticks cannot have gone out in 0.3 s
