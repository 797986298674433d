"""DBCs: thesis ch. 6 layout, Motorola packing against struct, codec vs cantools, CRC-8, bus load."""
from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from observer.api import ESTIMATE_NAMES
from observer.io.dbc import (DbcCodec, DbcError, crc8_j1850, frame_bits_worst_case, logger_dbc_path,
                             observer_dbc_path, bus_load, load_dbc)
from observer.cli.main import main


@pytest.fixture(scope="module")
def logger():
    return DbcCodec(logger_dbc_path())


@pytest.fixture(scope="module")
def obs():
    return DbcCodec(observer_dbc_path())


def test_thesis_calibration_multipliers(logger):
    # 6.6.7-6.6.10: Value = Digits * Multiplier + Offset, 16-bit ADC
    sig = {s.name: s for c in logger.codecs for s in c.signals}
    assert sig["fork_mm"].scale == pytest.approx(150 / 65535, rel=1e-15)
    assert sig["rear_stroke_mm"].scale == pytest.approx(75 / 65535, rel=1e-15)
    assert sig["steer_stroke_mm"].scale == pytest.approx(75 / 65535, rel=1e-15)
    assert sig["brake_front_bar"].scale == pytest.approx(100 / 65535, rel=1e-15)
    assert sig["brake_rear_bar"].scale == pytest.approx(100 / 65535, rel=1e-15)
    # full scale of the ADC is the sensor stroke
    assert 65535 * sig["fork_mm"].scale == pytest.approx(150.0)


def test_fast_frames_are_four_16bit_motorola_channels(logger, layout):
    assert len(layout.fast) == 4
    for c in layout.fast:
        assert c.length == 8 and len(c.signals) == 4 and c.cycle_time_s == pytest.approx(1 / 800)
        for s in c.message.signals:
            assert s.byte_order == "big_endian" and s.length == 16
    slow = {c.name: c.cycle_time_s for c in layout.slow}
    assert slow == {"LOG_GEAR": 0.01, "LOG_GPS_POS": 0.1, "LOG_GPS_VEL": 0.1}
    gps = logger["LOG_GPS_POS"]
    assert [s.length for s in gps.message.signals] == [32, 32]


def test_motorola_layout_matches_struct_packing(logger):
    """cantools (DBC bit numbering) must put raw digits exactly where '>HHHH' does."""
    rng = np.random.default_rng(7)
    for c in logger.codecs:
        for _ in range(20):
            raw = [int(rng.integers(s.raw_lo, s.raw_hi + 1)) for s in c.signals]
            via_cantools = c.message.encode(dict(zip(c.signal_names, raw)), scaling=False)
            fmt = ">" + "".join({(8, False): "B", (16, False): "H", (32, False): "I", (32, True): "i"}
                                [(sig.length, sig.is_signed)] for sig in c.message.signals)
            assert struct.calcsize(fmt) == c.length
            assert via_cantools == struct.pack(fmt, *raw), c.name
            assert c.pack_raw(raw) == via_cantools


def test_status_frame_bit_positions(obs):
    c = obs["OBS_STATUS"]
    assert not c.fast  # 4-bit and 1-bit fields go through cantools
    d = {n: 0 for n in c.signal_names}
    d.update(obs_crc8=0xA5, obs_state=2, obs_alive_counter=0xC, fault_bus_silent=1, fault_overrun=1,
             obs_bad_frames=0x1234, obs_step_time_us=0x0056)
    data = c.message.encode(d)
    assert data == bytes([0xA5, 0x2C, 0x01, 0x02, 0x12, 0x34, 0x00, 0x56])


@pytest.mark.parametrize("which", ["logger", "obs"])
def test_codec_matches_cantools(which, logger, obs):
    db = logger if which == "logger" else obs
    rng = np.random.default_rng(11)
    for c in db.codecs:
        for _ in range(25):
            phys = [rng.uniform(s.raw_lo, s.raw_hi) * s.scale + s.offset for s in c.signals]
            data = c.encode(phys)
            expect = c.message.decode(data, decode_choices=False)
            got = c.decode(data)
            for name, v in zip(c.signal_names, got):
                assert v == pytest.approx(expect[name], abs=1e-12), (c.name, name)
            # one quantisation step at most, half a step for rounding
            for s, p, v in zip(c.signals, phys, got):
                assert abs(v - p) <= 0.5 * s.scale * (1 + 1e-9)


def test_saturation_and_sna(obs, logger):
    fork = logger["LOG_SUSPENSION"]
    out = fork.decode(fork.encode([200.0, -5.0, 0.0, 50.0]))
    assert out[0] == pytest.approx(150.0) and out[1] == 0.0  # ADC saturates, never wraps
    motion = obs["OBS_MOTION"]
    out = motion.decode(motion.encode([20.0, math.nan, 0.1, -0.02]))
    assert out[0] == pytest.approx(20.0) and math.isnan(out[1])
    with pytest.raises(ValueError, match="no SNA"):
        fork.encode([math.nan, 0, 0, 0])


def test_observer_signals_are_estimate_names(obs):
    names = {n for c in obs.codecs if c.name != "OBS_STATUS" for n in c.signal_names}
    assert names == set(ESTIMATE_NAMES)
    assert all(len(n) <= 32 for n in names)


def test_crc8_sae_j1850():
    assert crc8_j1850(b"123456789") == 0x4B                 # catalogued check value
    # AUTOSAR SWS_CRCLibrary CRC8 (SAE J1850) examples
    assert crc8_j1850(bytes([0x00, 0x00, 0x00, 0x00])) == 0x59
    assert crc8_j1850(bytes([0xF2, 0x01, 0x83])) == 0x37
    assert crc8_j1850(bytes([0x0F, 0xAA, 0x00, 0x55])) == 0x79
    assert crc8_j1850(bytes([0xFF, 0xFF, 0xFF, 0xFF])) == 0x74


def test_bus_load_within_70_percent(logger, obs, capsys):
    assert frame_bits_worst_case(8) == 135 and frame_bits_worst_case(0) == 55
    assert frame_bits_worst_case(8, extended=True) == 160
    total = sum(m.load for m in bus_load(logger)) + sum(m.load for m in bus_load(obs))
    assert 0.5 < total <= 0.70
    assert main(["dbc", "load"]) == 0
    out = capsys.readouterr().out
    assert "logger_2d.dbc" in out and "observer.dbc" in out and "together" in out and "OK" in out
    assert main(["dbc", "load", "--limit", "0.5"]) == 1


def test_bad_dbc_names_file(tmp_path):
    p = tmp_path / "bad.dbc"
    p.write_text('VERSION ""\nBO_ 256 X: 8 N\n SG_ a : 7|16@0+ (1,0) [0|1] "" N\n SG_ b : 7|16@0+ (1,0) [0|1] "" N\n')
    with pytest.raises(DbcError, match="bad.dbc"):
        load_dbc(p)
    with pytest.raises(DbcError, match="not found"):
        load_dbc(tmp_path / "none.dbc")


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=200, deadline=None)
@given(data=st.data())
def test_decode_encode_within_half_a_step_property(data):
    db = DbcCodec(logger_dbc_path())
    codec = data.draw(st.sampled_from(db.codecs))
    values = [data.draw(st.floats(s.raw_lo * s.scale + s.offset, s.raw_hi * s.scale + s.offset,
                                  allow_nan=False)) for s in codec.signals]
    got = codec.decode(codec.encode(values))
    for s, v, g in zip(codec.signals, values, got):
        assert abs(g - v) <= 0.5 * s.scale * (1 + 1e-9) + 1e-12
