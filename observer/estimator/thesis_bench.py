"""`motobs bench` metrics of the assembled thesis observer (observer/estimator/thesis_observer.py).

* observer_step_us: one whole 800 Hz step (scheduled model + kinematic tables + both MF tyres with
  relaxation + force modules + wheel-speed KF + stroke/gyro corrections + rider CoM + TC/ABS), the
  numba kernel in its batch loop (what `motobs estimate` pays per tick).
* observer_step_python_us: the same step called from Python through ``ThesisObserver.step(sample)``
  (packed dispatch + the estimates dict): what the daemon pays per tick for its core.
* observer_realtime_factor: 1.25 ms / observer_step_us (target >= 50x at 800 Hz).
* thesis_daemon_realtime_factor, thesis_latency_p99_ms: the foundation's pipeline measurements
  (observer/io/bench_io.py: replay + daemon on a virtual bus with MCAP, as fast as possible; 2 s paced
  in real time) with the thesis core instead of the daemon config's default core.

Input: the foundation's kinematically consistent synthetic log (observer/io/synthetic.py).
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np


def run_bench() -> dict[str, float]:
    from observer.estimator.thesis_observer import ThesisObserver
    from observer.io.csvlog import read_log, write_log
    from observer.io.offline import iter_samples
    from observer.io.pipeline import run_pipeline
    from observer.io.synthetic import synthetic_log

    out: dict[str, float] = {}
    core = ThesisObserver()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        csv = tmp / "thesis_bench.csv"
        write_log(csv, synthetic_log(10.0, seed=11))
        log = read_log(csv)
        core.run_log(log)                                   # warm
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            est = core.run_log(log)
            best = min(best, time.perf_counter() - t0)
        n = len(est["t_s"])
        out["observer_step_us"] = best / n * 1e6
        out["observer_realtime_factor"] = (1.0 / 800.0) / (best / n)
        samples = list(iter_samples(log))
        core.reset()
        t0 = time.perf_counter()
        for s in samples:
            core.step(s)
        out["observer_step_python_us"] = (time.perf_counter() - t0) / len(samples) * 1e6

        s = run_pipeline(csv, tmp / "thesis.mcap", core=core, speed=None)
        out["thesis_daemon_realtime_factor"] = s["realtime_factor"]
        csv2 = tmp / "thesis_paced.csv"
        write_log(csv2, synthetic_log(2.0, seed=12))
        core.reset()
        s = run_pipeline(csv2, tmp / "thesis_paced.mcap", core=core, speed=1.0)
        out["thesis_latency_p50_ms"] = s["latency_p50_ms"]
        out["thesis_latency_p99_ms"] = s["latency_p99_ms"]
    return out
