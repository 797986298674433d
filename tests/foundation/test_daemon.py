"""Daemon: output frames and rates, status frame (alive counter, CRC-8, faults), bus silence, config."""
from __future__ import annotations

import logging
import math
import time
from collections import Counter

import can
import pytest

from observer.config import ConfigError
from observer.io.daemon import FAULT_SIGNALS, Daemon, load_daemon_config
from observer.io.dbc import DbcCodec, crc8_j1850, observer_dbc_path
from observer.io.replay import encode_log, iter_messages


@pytest.fixture(scope="module")
def obs():
    return DbcCodec(observer_dbc_path())


def _status(obs, msg):
    d = obs["OBS_STATUS"].message.decode(bytes(msg.data), decode_choices=False)
    return d


def test_outputs_rates_and_status(log_data, layout, obs):
    sent = []
    d = Daemon(send=sent.append)
    t = time.perf_counter()
    msgs = list(iter_messages(encode_log(log_data, layout)))
    for i, m in enumerate(msgs):
        now = t + (m.timestamp - msgs[0].timestamp)   # as if received in real time
        d.process_message(m, now)
        d.poll(now)
    d.close()
    counts = Counter(m.arbitration_id for m in sent)
    n = log_data.n_rows
    expect = {"OBS_TC_ABS": n / 2, "OBS_TYRE_FRONT": n / 4, "OBS_TYRE_REAR": n / 4, "OBS_MOTION": n / 4,
              "OBS_SLIP": n / 4, "OBS_POSITION": n / 16, "OBS_STATUS": 3.0 / 0.01}
    for name, k in expect.items():
        assert counts[obs[name].frame_id] == pytest.approx(k, abs=2), name
    status = [m for m in sent if m.arbitration_id == obs["OBS_STATUS"].frame_id]
    alive = [bytes(m.data)[1] & 0x0F for m in status]
    assert all((b - a) % 16 == 1 for a, b in zip(alive, alive[1:]))
    for m in status:
        assert bytes(m.data)[0] == crc8_j1850(bytes(m.data)[1:])
    states = [_status(obs, m)["obs_state"] for m in status]
    assert states[0] == 0 and 1 in states and states[-1] == 3
    motion = [obs["OBS_MOTION"].decode(bytes(m.data)) for m in sent if m.arbitration_id == obs["OBS_MOTION"].frame_id]
    assert all(15.0 < v[0] < 31.0 for v in motion)          # speed from the wheel, synthetic 14-30 m/s
    tyre = [obs["OBS_TYRE_FRONT"].decode(bytes(m.data)) for m in sent if m.arbitration_id == obs["OBS_TYRE_FRONT"].frame_id]
    assert all(math.isnan(v[0]) for v in tyre)              # baseline has no tyre model: SNA, not zero
    assert d.summary()["samples"] == n


def test_bus_silent_fault(log_data, layout, obs, caplog):
    sent = []
    d = Daemon(send=sent.append)
    msgs = list(iter_messages(encode_log(log_data, layout)))[:500]
    t = time.perf_counter()
    with caplog.at_level(logging.INFO, logger="motobs.daemon"):
        for m in msgs:
            d.process_message(m, t)
        sid = obs["OBS_STATUS"].frame_id
        for k in range(1, 26):                     # 250 ms of silence, polled every 10 ms
            d.poll(t + 0.01 * k)
        st = [_status(obs, m) for m in sent if m.arbitration_id == sid]
        silent = [s["fault_bus_silent"] for s in st]
        assert silent[:5] == [0] * 5 and silent[-1] == 1
        first = silent.index(1)
        assert 9 <= first <= 12                    # set once silence exceeds 100 ms
        assert st[-1]["obs_state"] == 2
        assert d.stats.bus_silent_events == 1
        assert any("no frame for more than 100 ms" in r.getMessage() for r in caplog.records)
        d.process_message(msgs[0], t + 0.3)        # traffic again: fault clears and it is logged
        d.poll(t + 0.31)
        last = _status(obs, [m for m in sent if m.arbitration_id == sid][-1])
        assert last["fault_bus_silent"] == 0
        assert any("bus active again" in r.getMessage() for r in caplog.records)


def test_faults_latch_for_one_status_period(log_data, layout, obs):
    sent = []
    d = Daemon(send=sent.append)
    t = time.perf_counter()
    d.process_message(can.Message(arbitration_id=0x7AB, is_extended_id=False, data=b"\x00"), t)
    d.poll(t + 0.0001)
    d.poll(t + 0.02)
    sid = obs["OBS_STATUS"].frame_id
    st = [_status(obs, m) for m in sent if m.arbitration_id == sid]
    assert st[0]["fault_unknown_id"] == 1 and st[0]["obs_bad_frames"] == 1
    assert st[1]["fault_unknown_id"] == 0 and st[1]["obs_bad_frames"] == 1


def test_core_exception_never_stops_the_daemon(log_data, layout, obs):
    class Exploding:
        def __init__(self):
            self.n = 0

        def reset(self):
            pass

        def step(self, sample):
            self.n += 1
            if self.n == 3:
                raise RuntimeError("boom")
            return {"speed_mps": 10.0}

    d = Daemon(core=Exploding(), send=lambda m: None)
    for m in list(iter_messages(encode_log(log_data, layout)))[:60]:
        d.process_message(m)
    assert d.stats.samples >= 10 and d.stats.core_errors == 1
    assert d.status_payload()["fault_core_error"] == 1


def _cfg(tmp_path, text):
    import yaml
    from observer.config import config_path
    base = yaml.safe_load(config_path("daemon.yaml").read_text())
    for path, value in text.items():
        node = base
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[k]
        if value is None:
            del node[keys[-1]]
        else:
            node[keys[-1]] = value
    base["dbc"] = {"logger": str(config_path("..", "can_dbc", "logger_2d.dbc")),
                   "observer": str(config_path("..", "can_dbc", "observer.dbc"))} | base.get("dbc_override", {})
    base["channels"] = str(config_path("channels.yaml"))
    p = tmp_path / "d.yaml"
    p.write_text(yaml.safe_dump(base))
    return p


@pytest.mark.parametrize("change, key, expected", [
    ({"tick.late_after_s": -1}, "tick.late_after_s", "a number > 0"),
    ({"tick.idle_close_s": 0.0005}, "tick.idle_close_s", "a number >"),
    ({"bus_silent_s": "fast"}, "bus_silent_s", "a number"),
    ({"mcap.compression": "gzip"}, "mcap.compression", "one of zstd, lz4, none"),
    ({"observer.core": "magic"}, "observer.core", "one of"),
    ({"bus.bitrate_bps": None}, "bus.bitrate_bps", "key is missing"),
])
def test_config_validation_names_file_key_and_expectation(tmp_path, change, key, expected):
    p = _cfg(tmp_path, change)
    with pytest.raises(ConfigError) as exc:
        load_daemon_config(p)
    msg = str(exc.value)
    assert str(p) in msg and f"'{key}'" in msg and expected in msg


def test_config_missing_dbc_file(tmp_path):
    p = _cfg(tmp_path, {})
    text = p.read_text().replace("logger_2d.dbc", "nope.dbc")
    p.write_text(text)
    with pytest.raises(ConfigError, match=r"'dbc.logger': expected an existing file"):
        load_daemon_config(p)


def test_default_config_loads(monkeypatch):
    monkeypatch.delenv("MOTOBS_DAEMON_CONFIG")
    cfg = load_daemon_config()
    assert cfg.core == "thesis" and cfg.bus_silent_s == 0.1 and cfg.status_period_s == 0.01
    assert len(FAULT_SIGNALS) == 10


def test_channels_yaml_validation(tmp_path):
    from observer.io.channels import load_channels
    from observer.config import config_path
    text = config_path("channels.yaml").read_text().replace("min: 0.0,    max: 100.0,   hold: false}", "min: 5.0, max: 1.0, hold: false}", 1)
    p = tmp_path / "ch.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=r"ch.yaml: key 'channels\[1\].max': expected a number > min \(5.0\)"):
        load_channels(p)


def test_run_on_a_silent_bus_subprocess(tmp_path):
    """`motobs run` with no traffic: stays up, sets fault_bus_silent, stops after --duration, MCAP readable."""
    import json
    import subprocess
    import sys
    from observer.io.mcap_log import read_messages
    mcap = tmp_path / "silent.mcap"
    proc = subprocess.run([sys.executable, "-m", "observer.cli.main", "run", "--interface", "virtual",
                           "--channel", "silent-test", "--duration", "0.4", "--mcap", str(mcap)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "no frame for more than 100 ms" in proc.stderr
    status = [p for _, _, p in read_messages(mcap, ["/observer/status"])]
    assert len(status) >= 10
    assert status[0]["fault_bus_silent"] == 0 and status[-1]["fault_bus_silent"] == 1
    assert json.loads(proc.stdout)["bus_silent_events"] == 1


def test_run_loop_closes_an_incomplete_tick_when_the_bus_goes_quiet(log_data, layout):
    """Daemon.run on a virtual bus: the last tick lacks a fast frame; it is closed after idle_close_s."""
    import threading
    from observer.api import FLAG_MISSING_FRAME
    from observer.io.replay import encode_log
    plan = encode_log(log_data, layout)
    tx = can.Bus(interface="virtual", channel="idle-test", preserve_timestamps=True)
    rx = can.Bus(interface="virtual", channel="idle-test")
    got = []
    d = Daemon()
    stop = threading.Event()
    th = threading.Thread(target=d.run, args=(rx, stop), kwargs={"on_sample": lambda s, e: got.append(s)})
    th.start()
    try:
        frames = [f for i in range(3) for f in plan.frames(i)][:-1]   # drop tick 2's last fast frame
        t = time.time()
        for k, (fid, data) in enumerate(frames):
            tx.send(can.Message(timestamp=t + 1e-4 * k, arbitration_id=fid, is_extended_id=False, data=data))
        deadline = time.monotonic() + 5.0
        while len(got) < 3 and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        stop.set()
        th.join(5)
        d.close()
        tx.shutdown()
        rx.shutdown()
    assert [s.tick for s in got] == [0, 1, 2]
    assert got[0].flags == got[1].flags == 0 and got[2].flags & FLAG_MISSING_FRAME
