"""The fast I/O paths against their references: generated codecs against cantools on every frame
and signal (in range, out of range, SNA/NaN), bit layouts on synthetic DBCs, the lean MCAP writer
against the mcap library byte for byte, WireMessage against python-can's deep copy, the assembler's
fresh masks and the MCAP topic rates."""
from __future__ import annotations

import copy
import io
import math
import random

import can
import cantools
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from observer.io.dbc import DbcCodec, FrameCodec, logger_dbc_path, observer_dbc_path
from observer.io.mcap_writer import ChunkedMcapWriter
from observer.io.wire import COPIED_SLOTS, WireMessage


@pytest.fixture(scope="module", params=["logger", "observer"])
def db(request):
    return DbcCodec(logger_dbc_path() if request.param == "logger" else observer_dbc_path())


def _width(sig):
    lo = -(1 << (sig.length - 1)) if sig.is_signed else 0
    return lo, lo + (1 << sig.length) - 1


def _random_raw(rng, codec):
    """Raw digits over the whole bit width: inside and outside the DBC [min, max], SNA included."""
    out = []
    for sig, spec in zip(codec.message.signals, codec.signals):
        lo, hi = _width(sig)
        pick = rng.random()
        if pick < 0.1:
            out.append(lo)
        elif pick < 0.2:
            out.append(hi)
        elif pick < 0.3 and spec.sna is not None:
            out.append(spec.sna)
        else:
            out.append(int(rng.integers(lo, hi + 1)))
    return out


def test_every_codec_is_compiled(db):
    assert all(c.compiled for c in db.codecs)
    assert all(c.fast for c in db.codecs if c.name != "OBS_STATUS")


def test_generated_decode_equals_cantools_on_every_frame_and_signal(db):
    rng = np.random.default_rng(3)
    for c in db.codecs:
        for _ in range(400):
            raw = _random_raw(rng, c)
            data = bytes(c.message.encode(dict(zip(c.signal_names, raw)), scaling=False, strict=False))
            assert c.pack_raw(raw) == data, c.name                       # layout (struct or bits)
            got = c.decode(data)
            scaled = c.message.decode(data, decode_choices=False)        # cantools scaling, no range check
            named = c.message.decode(data, decode_choices=True)
            for name, spec, v in zip(c.signal_names, c.signals, got):
                if spec.sna is not None and str(named[name]) == "SNA":
                    assert math.isnan(v), (c.name, name)                 # SNA -> NaN
                else:
                    assert v == scaled[name], (c.name, name, v, scaled[name])   # bit for bit
            assert _same(got, c._decode_generic(data))


def _same(a, b):
    return all((x == y) or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b))


def test_generated_encode_equals_cantools_in_and_out_of_range_and_sna(db):
    rng = np.random.default_rng(4)
    for c in db.codecs:
        for _ in range(300):
            values, expect = [], {}
            for sig, spec in zip(c.message.signals, c.signals):
                pick = rng.random()
                if pick < 0.15 and spec.sna is not None:
                    v, e = math.nan, "SNA"                              # cantools: the SNA choice
                elif pick < 0.3:                                         # beyond the DBC range: saturates
                    v = (spec.raw_hi + rng.uniform(1, 1e4)) * spec.scale + spec.offset
                    e = spec.raw_hi * spec.scale + spec.offset
                elif pick < 0.45:
                    v = (spec.raw_lo - rng.uniform(1, 1e4)) * spec.scale + spec.offset
                    e = spec.raw_lo * spec.scale + spec.offset
                else:
                    v = rng.uniform(spec.raw_lo, spec.raw_hi) * spec.scale + spec.offset
                    e = v
                values.append(float(v))
                expect[sig.name] = e
            data = c.encode(values)
            assert data == bytes(c.message.encode(expect, strict=False)), c.name
            assert data == c._encode_generic(values)
            assert data == c.encode_mapping(dict(zip(c.signal_names, values)))


def test_nan_without_sna_is_an_error_and_mapping_treats_non_finite_as_nan():
    log = DbcCodec(logger_dbc_path())
    fork = log["LOG_SUSPENSION"]
    with pytest.raises(ValueError, match="LOG_SUSPENSION.fork_mm: NaN cannot be encoded"):
        fork.encode([math.nan, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="no SNA"):
        fork.encode_mapping({"fork_mm": math.inf, "rear_stroke_mm": 0.0, "steer_stroke_mm": 0.0,
                             "brake_front_bar": 0.0})
    motion = DbcCodec(observer_dbc_path())["OBS_MOTION"]
    sna = motion.encode([math.nan] * 4)
    for bad in (math.inf, -math.inf, None, "x", np.float64("nan")):
        assert motion.encode_mapping(dict.fromkeys(motion.signal_names, bad)) == sna
    # numpy scalars and ints are numbers, like floats
    m = {"speed_mps": np.float64(20.0), "roll_rad": np.float32(0.25), "yaw_rad": 1, "steer_rad": -0.01}
    assert motion.encode_mapping(m) == motion.encode([20.0, 0.25, 1.0, -0.01])


_SYNTH_DBC = '''VERSION ""
BS_:
BU_: A
BO_ 100 MIXED: 8 A
 SG_ intel_u12 : 0|12@1+ (0.5,-10) [-10|2037.5] "" A
 SG_ intel_s7 : 12|7@1- (1,0) [-64|63] "" A
 SG_ moto_u3 : 23|3@0+ (1,0) [0|7] "" A
 SG_ moto_s13 : 28|13@0- (0.25,1) [-1023|1024.75] "" A
 SG_ intel_b1 : 47|1@1+ (1,0) [0|1] "" A
 SG_ moto_u20 : 46|20@0+ (1,0) [0|1048575] "" A
BO_ 101 INTEL: 6 A
 SG_ a : 0|16@1- (0.01,0) [-327.68|327.67] "" A
 SG_ b : 16|5@1+ (1,0) [0|31] "" A
 SG_ c : 21|27@1+ (1,0) [0|134217727] "" A
'''


def test_bit_layouts_match_cantools_for_intel_motorola_and_mixed(tmp_path):
    p = tmp_path / "synth.dbc"
    p.write_text(_SYNTH_DBC)
    db = cantools.database.load_file(str(p), strict=True)
    rng = np.random.default_rng(5)
    for m in db.messages:
        c = FrameCodec(m, str(p))
        assert c.compiled and not c.fast
        for _ in range(500):
            raw = [int(rng.integers(*_width(s))) if rng.random() < 0.8 else _width(s)[rng.integers(2)]
                   for s in m.signals]
            data = bytes(m.encode(dict(zip(c.signal_names, raw)), scaling=False, strict=False))
            assert c.pack_raw(raw) == data, (m.name, raw)
            assert list(c._unpack(data)) == raw
            want = m.decode(data, decode_choices=False)
            assert c.decode(data) == [want[n] for n in c.signal_names]


# ---------------------------------------------------------------------------------------------
_CT = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}


@pytest.mark.parametrize("compression", list(_CT))
def test_chunked_writer_is_byte_identical_to_the_mcap_library(compression):
    rng = random.Random(9)
    a, b = io.BytesIO(), io.BytesIO()
    lib = Writer(a, chunk_size=3000, compression=_CT[compression])
    ours = ChunkedMcapWriter(b, chunk_size=3000, compression=compression)
    for w in (lib, ours):
        w.start(profile="motobs", library="test")
        sid = w.register_schema(name="S", encoding="jsonschema", data=b'{"type":"object"}')
        for topic in ("/a", "/b", "/c"):
            w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
    t = 5 * 10**9
    for i in range(2000):
        t += rng.randint(-3000, 1_500_000)                   # mostly increasing, sometimes not
        cid, data = rng.choice([1, 2, 2, 3]), bytes(rng.randrange(256) for _ in range(rng.randint(0, 120)))
        lib.add_message(cid, log_time=t, data=data, publish_time=t + 1, sequence=i)
        ours.add_message(cid, t, data, t + 1, i)
        if i % 450 == 0:
            lib.flush()
            ours.flush()
    lib.finish()
    ours.finish()
    assert b.getvalue() == a.getvalue()
    s = make_reader(io.BytesIO(b.getvalue())).get_summary()
    assert s.statistics.message_count == 2000


def test_chunked_writer_zstd_level_1_reads_back(tmp_path):
    from observer.io.mcap_log import McapLogger, json_schema, read_messages
    p = tmp_path / "z1.mcap"
    with McapLogger(p, chunk_size_bytes=2048, zstd_level=1) as m:
        m.add_topic("/x", json_schema("X", ("a", "t")))
        for i in range(500):
            m.log("/x", 1.0 + i * 1.25e-3, {"a": float(i), "t": i, "n": float("nan")})
    msgs = list(read_messages(p))
    assert [q["t"] for _, _, q in msgs] == list(range(500))
    assert all(q["n"] is None for _, _, q in msgs)
    assert [lt for _, lt, _ in msgs] == [round((1.0 + i * 1.25e-3) * 1e9) for i in range(500)]
    with open(p, "rb") as fh:
        s = make_reader(fh).get_summary()
    assert s.statistics.message_count == 500 and s.statistics.chunk_count > 10


def test_to_json_numpy_and_fallback():
    from observer.io.mcap_log import to_json
    import json
    payload = {"f": np.float64(1.5), "g": np.float32(0.25), "i": np.int64(7), "b": np.bool_(True),
               "nan": np.float64("nan"), "inf": float("inf"), "big": 1 << 70, "arr": np.array([1.0, np.nan])}
    assert json.loads(to_json(payload)) == {"f": 1.5, "g": 0.25, "i": 7, "b": True, "nan": None, "inf": None,
                                            "big": 1 << 70, "arr": [1.0, None]}


# ---------------------------------------------------------------------------------------------
def test_wire_message_copy_equals_python_can_copy():
    assert COPIED_SLOTS == set(can.Message.__slots__) - {"__weakref__"}   # a new python-can slot fails here
    m = WireMessage(timestamp=12.345678, arbitration_id=0x1ABCDEF, is_extended_id=True, is_remote_frame=False,
                    is_error_frame=False, channel="vcan0", dlc=8, data=b"\x01\x02\x03\x04\x05\x06\x07\x08",
                    is_fd=False, is_rx=False, bitrate_switch=False, error_state_indicator=True)
    ours = copy.deepcopy(m)
    ref = can.Message.__deepcopy__(m, {})
    assert type(ours) is WireMessage
    for slot in COPIED_SLOTS:
        assert getattr(ours, slot) == getattr(ref, slot), slot
    assert ours.equals(m, timestamp_delta=0)
    assert ours.data is not m.data
    ours.data[0] = 0xFF
    assert m.data[0] == 0x01
    m2 = WireMessage(arbitration_id=1, data=b"\x00", channel=["a", "list"])    # mutable channel: deep-copied
    c2 = copy.deepcopy(m2)
    assert c2.channel == m2.channel and c2.channel is not m2.channel


def test_wire_message_through_the_virtual_bus():
    name = f"wire-{random.random()}"
    tx = can.Bus(interface="virtual", channel=name, preserve_timestamps=True)
    rx = can.Bus(interface="virtual", channel=name)
    try:
        sent = WireMessage(timestamp=3.25, arbitration_id=0x110, is_extended_id=False, dlc=8, data=bytes(range(8)))
        tx.send(sent)
        got = rx.recv(timeout=1.0)
        assert got is not sent and got.timestamp == 3.25 and bytes(got.data) == bytes(range(8)) and got.is_rx
        assert got.arbitration_id == 0x110 and not got.is_extended_id and got.channel == name
    finally:
        tx.shutdown()
        rx.shutdown()


# ---------------------------------------------------------------------------------------------
def test_fresh_arrays_are_not_shared_between_samples(layout, log_data):
    from observer.io.offline import iter_samples
    samples = list(iter_samples(log_data, layout))
    a, b = samples[10], samples[11]
    assert a.fresh is not b.fresh and a.values is not b.values
    before = b.fresh.copy()
    a.fresh[:] = False
    a.values[:] = -1.0
    np.testing.assert_array_equal(b.fresh, before)
    assert not np.any(b.values == -1.0)


def test_out_of_range_fast_and_slow_and_last_slow_value_in_a_tick_decides(layout, log_data):
    """A slow frame twice in one tick: the second decides freshness (good, then bad -> held, not fresh)."""
    from observer.api import FLAG_OUT_OF_RANGE
    from observer.io.assembly import TickAssembler
    from observer.io.replay import encode_log, iter_messages
    msgs = list(iter_messages(encode_log(log_data, layout)))
    tick_id = layout.tick.frame_id
    gear = layout.codec["LOG_GEAR"]
    starts = [i for i, m in enumerate(msgs) if m.arbitration_id == tick_id]
    t = next(t for t in range(40, 100) if starts[t + 1] - starts[t] == 1 + len(layout.fast))  # no slow frame
    k = starts[t] + 1
    good = can.Message(timestamp=msgs[k].timestamp, arbitration_id=gear.frame_id, is_extended_id=False,
                       data=gear.encode([3.0]))
    bad = can.Message(timestamp=msgs[k].timestamp, arbitration_id=gear.frame_id, is_extended_id=False,
                      data=gear.pack_raw([200]))            # 200 > channels.yaml max 6
    events = []
    asm = TickAssembler(layout, on_event=lambda kind, text: events.append(kind))
    out = []
    for i, m in enumerate(msgs):
        if i == k:
            out += asm.push(good)
            out += asm.push(bad)
        out += asm.push(m)
    j = layout.channels.index["gear"]
    s = out[t]
    assert s.flags & FLAG_OUT_OF_RANGE and not s.fresh[j] and s.values[j] == 3.0    # good value held
    assert asm.counters.out_of_range == 1 and asm.counters.out_of_range_by_channel == {"gear": 1}
    assert events.count("out_of_range") == 1 and not out[t + 1].flags & FLAG_OUT_OF_RANGE


def test_mcap_topic_rates_follow_the_config(tmp_path, log_data, layout):
    from observer.io.daemon import Daemon, load_daemon_config
    from observer.io.mcap_log import read_messages
    from observer.io.replay import encode_log, iter_messages
    cfg = load_daemon_config()
    assert (cfg.mcap_raw_every_ticks, cfg.mcap_estimate_every_ticks, cfg.mcap_tc_abs_every_ticks) == (1, 2, 2)
    path = tmp_path / "rates.mcap"
    d = Daemon(cfg, send=lambda m: None, mcap_path=path)
    ests = {}
    for m in iter_messages(encode_log(log_data, layout)):
        for s, e in d.process_message(m):
            ests[s.tick] = e
    d.close()
    by_topic: dict[str, list] = {}
    for topic, log_time, p in read_messages(path):
        by_topic.setdefault(topic, []).append((log_time, p))
    n = log_data.n_rows
    for topic, every in (("/logger/raw", 1), ("/observer/estimate", 2), ("/observer/tc_abs", 2)):
        ticks = [p["tick"] for _, p in by_topic[topic]]
        assert ticks == list(range(0, n, every)), topic
        assert all(lt == round(p["t_s"] * 1e9) for lt, p in by_topic[topic])       # log time = sample time
    for _, p in by_topic["/observer/tc_abs"]:
        e = ests[p["tick"]]
        for k in ("tc_torque_reduction_nm", "abs_front_factor", "abs_rear_factor"):
            assert (p[k] is None and math.isnan(e[k])) or p[k] == e[k]


def test_mcap_rate_keys_are_validated(tmp_path):
    import yaml
    from observer.config import ConfigError, config_path
    from observer.io.daemon import load_daemon_config
    base = yaml.safe_load(config_path("daemon.yaml").read_text())
    base["dbc"] = {"logger": str(config_path("..", "can_dbc", "logger_2d.dbc")),
                   "observer": str(config_path("..", "can_dbc", "observer.dbc"))}
    base["channels"] = str(config_path("channels.yaml"))
    base["mcap"]["estimate_every_ticks"] = 0
    p = tmp_path / "d.yaml"
    p.write_text(yaml.safe_dump(base))
    with pytest.raises(ConfigError, match="mcap.estimate_every_ticks"):
        load_daemon_config(p)


def test_every_output_frame_has_its_estimate_in_the_mcap(tmp_path, log_data, layout):
    """The estimate topic's rate divides every output cycle: each frame sent on CAN can be checked
    against the logged estimate of its tick (tools/vcan_vm/run-integration does this on vcan)."""
    from observer.io.daemon import Daemon
    from observer.io.dbc import DbcCodec, observer_dbc_path
    from observer.io.mcap_log import read_messages
    from observer.io.replay import encode_log, iter_messages
    sent = []
    path = tmp_path / "out.mcap"
    d = Daemon(send=sent.append, mcap_path=path)
    for m in iter_messages(encode_log(log_data, layout)):
        d.process_message(m)
    d.close()
    est = {p["tick"]: p for _, _, p in read_messages(path, ["/observer/estimate"])}
    obs = DbcCodec(observer_dbc_path())
    checked = 0
    for c in obs.codecs:
        if c.name == "OBS_STATUS":
            continue
        every = max(1, round(c.cycle_time_s * 800))
        frames = [bytes(m.data) for m in sent if m.arbitration_id == c.frame_id]
        assert len(frames) == math.ceil(log_data.n_rows / every)
        for k, data in enumerate(frames):
            e = est[k * every]
            want = [math.nan if e[n] is None else e[n] for n in c.signal_names]
            assert data == c.encode(want), (c.name, k)
            checked += 1
    assert checked > 1000
