"""`motobs bench`: measured speed of every hot path, gathered from plug-in modules.

Each module in BENCH_MODULES exposes ``run_bench() -> dict[str, float]`` returning named
metrics (e.g. ``{"tyre_eval_us": 3.1}``), measured in that call with time.perf_counter and
after a warm-up (numba compilation excluded). Speed is measured here, never asserted in tests.
"""
from __future__ import annotations

import importlib
import json
import time
from typing import Callable

# Add a line here when a subsystem brings a benchmark.
BENCH_MODULES: tuple[str, ...] = (
    "observer.tyre.bench",       # tyre_eval_us (scalar, both tyres), tyre_eval_vec_us_per_point
    "observer.estimator.bench",  # wheel-speed KF numba vs filterpy, TC/ABS, gyro correction, rider CoM
    "observer.io.bench_io",      # frame codec, tick assembly, daemon per tick, realtime factor, latency p99
    "observer.model.scheduled",  # model_step_us (scheduled 800 Hz step), model_nonlinear_kf_us, _udot_us
    "firmware_sim.bench",        # sensor chain sim-s per wall-s, lap planning, rider loop, projection,
                                 # simulate_realtime_factor (truth plant lap with sensors), vehicle_rk4_step_us
    "observer.forces.bench",     # forces_u_in_us (whole Table 4.9 input stage, numba)
    "observer.estimator.thesis_bench",  # observer_step_us, observer_realtime_factor, thesis core in the daemon
)


def time_call(fn: Callable[[], object], *, min_time_s: float = 0.5, warmup: int = 3) -> float:
    """Mean seconds per call of fn, repeating until min_time_s has passed."""
    for _ in range(warmup):
        fn()
    n = 0
    t0 = time.perf_counter()
    while True:
        fn()
        n += 1
        elapsed = time.perf_counter() - t0
        if elapsed >= min_time_s:
            return elapsed / n


def run_all(only: list[str] | None = None) -> dict[str, float]:
    results: dict[str, float] = {}
    for name in BENCH_MODULES:
        if only and not any(o in name for o in only):
            continue
        module = importlib.import_module(name)
        results.update(module.run_bench())
    return results


def register(sub) -> None:
    p = sub.add_parser("bench", help="measure the speed of every hot path (microseconds, real-time factors)")
    p.add_argument("--json", metavar="OUT.json", help="also write the metrics as JSON")
    p.add_argument("--only", action="append", metavar="MODULE",
                   help="run only benchmark modules whose name contains this (repeatable)")
    p.set_defaults(func=_cmd)


def _cmd(args) -> int:
    results = run_all(args.only)
    width = max((len(k) for k in results), default=10)
    for key, value in results.items():
        print(f"{key:<{width}}  {value:12.4g}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return 0
