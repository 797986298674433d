"""Slow: a 30 s ride through replay -> virtual bus -> daemon -> MCAP, checked sample by sample."""
from __future__ import annotations

import numpy as np
import pytest

from observer.io.csvlog import read_log, write_log
from observer.io.mcap_log import read_messages
from observer.io.pipeline import run_pipeline
from observer.io.synthetic import synthetic_log


@pytest.mark.slow
def test_long_ride_through_daemon_into_mcap(tmp_path, layout):
    csv = tmp_path / "long.csv"
    write_log(csv, synthetic_log(30.0, seed=21, t0=100.0))
    log = read_log(csv)
    mcap = tmp_path / "long.mcap"
    s = run_pipeline(csv, mcap, speed=None)
    assert s["samples"] == log.n_rows and s["flagged_samples"] == 0
    assert s["decode_errors"] == s["unknown_id"] == s["wrong_dlc"] == s["missing_frames"] == 0
    raw = [p for _, _, p in read_messages(mcap, ["/logger/raw"])]
    assert len(raw) == log.n_rows
    got = np.array([[r[n] for n in layout.channels.names] for r in raw])
    assert np.all(np.abs(got - log.matrix()) <= layout.quantum)
    est = [p for _, _, p in read_messages(mcap, ["/observer/estimate"])]
    speed = np.array([e["speed_mps"] for e in est])
    ticks = np.array([e["tick"] for e in est])                 # 400 Hz: every 2nd tick (daemon.yaml)
    assert list(ticks) == list(range(0, log.n_rows, 2))
    np.testing.assert_allclose(speed, log["wheel_front_radps"][ticks] * 0.291, atol=0.005 * 0.291 + 1e-9)
