"""Tick assembly: one sample per tick; missing, late, lost, bad frames flagged and counted, never fatal."""
from __future__ import annotations

import can
import numpy as np
import pytest

from observer.api import FLAG_LATE_FRAME, FLAG_MISSING_FRAME, FLAG_OUT_OF_RANGE, FLAG_TICK_GAP
from observer.io.assembly import TickAssembler
from observer.io.replay import encode_log, iter_messages


@pytest.fixture(scope="module")
def messages(log_data, layout):
    return list(iter_messages(encode_log(log_data, layout)))


def _run(layout, msgs, **kw):
    events = []
    asm = TickAssembler(layout, on_event=lambda k, t: events.append((k, t)), **kw)
    out = []
    for m in msgs:
        out.extend(asm.push(m))
    out.extend(asm.flush())
    return out, asm.counters, events


def test_clean_stream_gives_one_unflagged_sample_per_tick(layout, messages, log_data):
    samples, c, events = _run(layout, messages)
    assert len(samples) == log_data.n_rows and c.samples == log_data.n_rows
    assert not events and all(s.flags == 0 for s in samples)
    assert [s.tick for s in samples] == list(range(log_data.n_rows))
    np.testing.assert_allclose([s.t_s for s in samples], log_data.t_s, atol=5e-6)
    assert all(s.fresh[[layout.channels.index[n] for n in ("rpm", "fork_mm", "wz_radps")]].all() for s in samples)
    gps = layout.channels.index["gps_lat_deg"]
    n_fresh_gps = sum(bool(s.fresh[gps]) for s in samples)
    assert 25 <= n_fresh_gps <= 35  # about 10 Hz over 3 s


def test_missing_frame_is_flagged_and_held_not_invented(layout, messages):
    susp = layout.codec["LOG_SUSPENSION"].frame_id
    tick_id = layout.tick.frame_id
    ticks = [i for i, m in enumerate(messages) if m.arbitration_id == tick_id]
    drop = next(i for i in range(ticks[100], ticks[101]) if messages[i].arbitration_id == susp)
    samples, c, events = _run(layout, messages[:drop] + messages[drop + 1:])
    s99, s100, s101 = samples[99], samples[100], samples[101]
    assert s100.flags & FLAG_MISSING_FRAME and not s101.flags and not s99.flags
    j = layout.channels.index["fork_mm"]
    assert not s100.fresh[j] and s100.values[j] == s99.values[j]   # held, not interpolated
    assert s100.fresh[layout.channels.index["rpm"]]
    assert c.missing_frames == 1 and any(k == "missing_frame" for k, _ in events)


def test_late_and_orphan_frames(layout, messages):
    tick_id = layout.tick.frame_id
    ticks = [i for i, m in enumerate(messages) if m.arbitration_id == tick_id]
    msgs = [m for m in messages]
    # frame of tick 50 delayed by 1.1 ms on the wire: used, sample flagged late
    i = ticks[50] + 2
    m = msgs[i]
    msgs[i] = can.Message(timestamp=msgs[ticks[50]].timestamp + 0.0011, arbitration_id=m.arbitration_id,
                          is_extended_id=False, data=m.data)
    # the same fast frame twice in tick 60: the second is dropped as late (not filed into tick 61)
    j = ticks[60] + 1
    msgs.insert(j + 1, msgs[j])
    samples, c, events = _run(layout, msgs)
    assert samples[50].flags & FLAG_LATE_FRAME and not samples[50].flags & FLAG_MISSING_FRAME
    assert not samples[61].flags and c.late_frames == 2


def test_lost_tick_frame(layout, messages):
    tick_id = layout.tick.frame_id
    ticks = [i for i, m in enumerate(messages) if m.arbitration_id == tick_id]
    msgs = messages[:ticks[200]] + messages[ticks[201]:]   # whole tick 200 lost
    samples, c, _ = _run(layout, msgs)
    assert len(samples) == len(ticks) - 1
    assert samples[200].tick == 201 and samples[200].flags & FLAG_TICK_GAP and c.lost_ticks == 1


def test_bad_frames_are_counted_and_never_stop(layout, messages):
    tick_id = layout.tick.frame_id
    ticks = [i for i, m in enumerate(messages) if m.arbitration_id == tick_id]
    bad = [can.Message(timestamp=messages[ticks[10]].timestamp, arbitration_id=0x7FF, is_extended_id=False, data=b"\x01\x02"),
           can.Message(timestamp=messages[ticks[10]].timestamp, arbitration_id=0x110, is_extended_id=False, data=b"\x00" * 5),
           can.Message(timestamp=messages[ticks[10]].timestamp, is_error_frame=True)]
    msgs = messages[:ticks[10] + 1] + bad + messages[ticks[10] + 1:]
    samples, c, events = _run(layout, msgs)
    assert (c.unknown_id, c.wrong_dlc, c.error_frames) == (1, 1, 1)
    assert len(samples) == len(ticks) and not samples[10].flags
    kinds = {k for k, _ in events}
    assert {"unknown_id", "wrong_dlc", "error_frame"} <= kinds
    assert any("0x7FF" in t for k, t in events if k == "unknown_id")


def test_out_of_range_value(layout, messages):
    eng = layout.codec["LOG_ENGINE"]
    tick_id = layout.tick.frame_id
    ticks = [i for i, m in enumerate(messages) if m.arbitration_id == tick_id]
    k = next(i for i in range(ticks[5], ticks[6]) if messages[i].arbitration_id == eng.frame_id)
    vals = eng.decode(bytes(messages[k].data))
    vals[0] = 16300.0                   # rpm representable but above channels.yaml max 16000
    msgs = list(messages)
    msgs[k] = can.Message(timestamp=messages[k].timestamp, arbitration_id=eng.frame_id, is_extended_id=False,
                            data=eng.encode(vals))
    samples, c, _ = _run(layout, msgs)
    j = layout.channels.index["rpm"]
    assert samples[5].flags & FLAG_OUT_OF_RANGE and not samples[5].fresh[j]
    assert samples[5].values[j] == samples[4].values[j]          # held, the bad value is not used
    assert c.out_of_range_by_channel == {"rpm": 1} and not samples[6].flags


def test_idle_close_bounds_latency(layout, messages):
    tick_id = layout.tick.frame_id
    ticks = [i for i, m in enumerate(messages) if m.arbitration_id == tick_id]
    asm = TickAssembler(layout, idle_close_s=0.005)
    out = []
    for m in messages[:ticks[3] + 3]:     # tick 3 incomplete, then silence
        out.extend(asm.push(m))
    assert len(out) == 3
    last = messages[ticks[3] + 2].timestamp
    assert asm.poll(last + 0.004) == []
    closed = asm.poll(last + 0.006)
    assert len(closed) == 1 and closed[0].flags & FLAG_MISSING_FRAME
