"""`motobs bench` metrics of the foundation I/O (observer/io): codec, assembly, daemon, pipeline.

Per-tick figures are microseconds per 800 Hz tick of a 5 s synthetic log (about 5.15 frames a
tick), best of a few runs (the machine is shared; the best run is the least disturbed one):

* ``io_daemon_tick_us`` / ``io_daemon_mcap_tick_us``: ``Daemon.process_message`` over frames
  already received (decode, assemble, core step, encode outputs, MCAP), without and with MCAP;
  ``io_daemon_path_us`` is the MCAP figure less the core step (the I/O path alone);
  ``*_cpu_us``: the same from process CPU time (less disturbed by other processes).
* the in-process pipeline's two halves, separately, on python-can's virtual bus:
  ``io_replay_tick_us`` (replay_to_bus sending every frame; a receiving bus attached) and
  ``io_daemon_run_tick_us`` (``Daemon.run`` with MCAP receiving the same frames from the bus and
  sending its outputs on it). With one GIL the pipeline costs about their sum per tick.
* ``daemon_realtime_factor``: both halves together (``run_pipeline --max``, MCAP on), best of 3;
  ``daemon_realtime_factor_cpu``: the same runs' log time over process CPU time (set-up included),
  the factor a core of its own would give on this shared machine;
  ``latency_p50_ms`` / ``latency_p99_ms``: frame-in to outputs-sent, paced in real time.
"""
from __future__ import annotations

import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from observer.bench import time_call


_CPU: dict[str, float] = {}   # best process CPU time per tick of the last _best_per_tick call


def _best_per_tick(make, run, n_ticks: int, repeats: int = 3) -> tuple[float, object]:
    """Best wall time per tick of run(make()) over repeats (set-up excluded); returns (us, last state).
    The best CPU time per tick goes to _CPU["us"] (less disturbed by other processes on the machine)."""
    best, best_cpu, state = float("inf"), float("inf"), None
    for _ in range(repeats):
        state = make()
        t0, c0 = time.perf_counter(), time.process_time()
        run(state)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    _CPU["us"] = best_cpu / n_ticks * 1e6
    return best / n_ticks * 1e6, state


def run_bench() -> dict[str, float]:
    from observer.io.assembly import TickAssembler
    from observer.io.csvlog import read_log, write_log
    from observer.io.daemon import Daemon
    from observer.io.layout import logger_layout
    from observer.io.offline import iter_samples
    from observer.io.pipeline import run_pipeline, virtual_bus
    from observer.io.replay import encode_log, iter_messages, replay_to_bus
    from observer.io.synthetic import synthetic_log

    out: dict[str, float] = {}
    layout = logger_layout()
    codec = layout.fast[0]
    values = [1.0, -2.0, 9.81, 0.1]
    data = codec.encode(values)
    out["io_encode_frame_us"] = time_call(lambda: codec.encode(values), min_time_s=0.3) * 1e6
    out["io_decode_frame_us"] = time_call(lambda: codec.decode(data), min_time_s=0.3) * 1e6
    out["io_cantools_decode_frame_us"] = time_call(lambda: codec.message.decode(data), min_time_s=0.3) * 1e6

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        csv5 = tmp / "bench5.csv"
        write_log(csv5, synthetic_log(5.0, seed=9))
        log = read_log(csv5)
        n = log.n_rows
        out["io_csv_read_rows_per_s"] = n / time_call(lambda: read_log(csv5), min_time_s=0.3, warmup=1)
        plan = encode_log(log, layout)
        msgs = list(iter_messages(plan))

        def assemble(asm):
            for m in msgs:
                asm.push(m)
        out["io_assemble_tick_us"], _ = _best_per_tick(lambda: TickAssembler(layout), assemble, n)

        def process(d):
            for m in msgs:
                d.process_message(m)
            d.close()
        out["io_daemon_tick_us"], _ = _best_per_tick(lambda: Daemon(send=lambda m: None), process, n)
        out["io_daemon_mcap_tick_us"], d = _best_per_tick(
            lambda: Daemon(send=lambda m: None, mcap_path=tmp / "offline.mcap"), process, n)
        mcap_cpu = _CPU["us"]
        out["io_core_step_us"] = float(np.mean(d.stats.step_s)) * 1e6   # as the daemon timed it (wall)
        out["io_daemon_path_us"] = out["io_daemon_mcap_tick_us"] - out["io_core_step_us"]
        samples = list(iter_samples(log, layout))

        def steps(core):
            for smp in samples:
                core.step(smp)
        _best_per_tick(lambda: (d.core.reset(), d.core)[1], steps, n)     # the same core, CPU time
        out["io_daemon_path_cpu_us"] = mcap_cpu - _CPU["us"]
        # daemon alone (frames already received): log time / processing time
        out["daemon_offline_realtime_factor"] = layout.channels.period_s / (out["io_daemon_mcap_tick_us"] * 1e-6)

        # the two halves of the in-process pipeline, one at a time, on a virtual bus
        buses = []

        def bus_pair():
            name = f"motobs-bench-{len(buses)}-{time.monotonic_ns()}"
            pair = (virtual_bus(name, sender=True), virtual_bus(name))
            buses.extend(pair)
            return pair
        try:
            pairs = []

            def replay(pair):
                replay_to_bus(plan, pair[0], speed=None)
                pairs.append(pair)
            out["io_replay_tick_us"], _ = _best_per_tick(bus_pair, replay, n)
            out["io_replay_tick_cpu_us"] = _CPU["us"]

            def make_run():
                tx, rx = pairs.pop()
                while tx.recv(timeout=0) is not None:
                    pass
                return Daemon(mcap_path=tmp / "run.mcap"), rx

            def run(state):
                daemon, rx = state
                stop = threading.Event()
                daemon.run(rx, stop, on_sample=lambda s, e: stop.set() if daemon.stats.samples >= n else None)
                daemon.close()
            out["io_daemon_run_tick_us"], _ = _best_per_tick(make_run, run, n)
            out["io_daemon_run_tick_cpu_us"] = _CPU["us"]
        finally:
            for b in buses:
                b.shutdown()

        # replay and daemon in one process (GIL shared), --max, with MCAP: what `motobs run --replay --max`
        # does; best of 3 (wall clock), and log time / process CPU time (what one idle core would give;
        # includes the pipeline's set-up: reading the CSV, encoding the frames)
        best_rtf, best_cpu_rtf = 0.0, 0.0
        for _ in range(3):
            c0 = time.process_time()
            s = run_pipeline(csv5, tmp / "bench.mcap", speed=None)
            cpu = time.process_time() - c0
            best_rtf = max(best_rtf, s["realtime_factor"])
            best_cpu_rtf = max(best_cpu_rtf, s["log_s"] / cpu)
        out["daemon_realtime_factor"] = best_rtf
        out["daemon_realtime_factor_cpu"] = best_cpu_rtf

        csv2 = tmp / "bench2.csv"
        write_log(csv2, synthetic_log(2.0, seed=10))
        # paced in real time for 2 s: from the daemon receiving a tick's last frame to its outputs sent
        s = run_pipeline(csv2, tmp / "paced.mcap", speed=1.0)
        out["latency_p50_ms"] = s["latency_p50_ms"]
        out["latency_p99_ms"] = s["latency_p99_ms"]
    return out
