"""`motobs bench` metrics of the foundation I/O (observer/io): codec, assembly, daemon, pipeline."""
from __future__ import annotations

import tempfile
from pathlib import Path

from observer.bench import time_call


def run_bench() -> dict[str, float]:
    from observer.io.csvlog import read_log, write_log
    from observer.io.daemon import Daemon
    from observer.io.layout import logger_layout
    from observer.io.pipeline import run_pipeline
    from observer.io.replay import encode_log, iter_messages
    from observer.io.synthetic import synthetic_log
    from observer.io.assembly import TickAssembler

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
        out["io_csv_read_rows_per_s"] = log.n_rows / time_call(lambda: read_log(csv5), min_time_s=0.3, warmup=1)
        msgs = list(iter_messages(encode_log(log, layout)))

        def assemble():
            asm = TickAssembler(layout)
            for m in msgs:
                asm.push(m)
        out["io_assemble_tick_us"] = time_call(assemble, min_time_s=0.3, warmup=1) / log.n_rows * 1e6

        def daemon_offline():
            d = Daemon(send=lambda m: None)
            for m in msgs:
                d.process_message(m)
        out["io_daemon_tick_us"] = time_call(daemon_offline, min_time_s=0.5, warmup=1) / log.n_rows * 1e6

        def daemon_offline_mcap():
            d = Daemon(send=lambda m: None, mcap_path=tmp / "offline.mcap")
            for m in msgs:
                d.process_message(m)
            d.close()
        out["io_daemon_mcap_tick_us"] = time_call(daemon_offline_mcap, min_time_s=0.5, warmup=1) / log.n_rows * 1e6
        # daemon alone (frames already received): log time / processing time
        out["daemon_offline_realtime_factor"] = layout.channels.period_s / (out["io_daemon_mcap_tick_us"] * 1e-6)

        # replay and daemon in one process (GIL shared), --max, with MCAP: what `motobs run --replay --max` does
        s = run_pipeline(csv5, tmp / "bench.mcap", speed=None)
        out["daemon_realtime_factor"] = s["realtime_factor"]

        csv2 = tmp / "bench2.csv"
        write_log(csv2, synthetic_log(2.0, seed=10))
        # paced in real time for 2 s: from the daemon receiving a tick's last frame to its outputs sent
        s = run_pipeline(csv2, tmp / "paced.mcap", speed=1.0)
        out["latency_p50_ms"] = s["latency_p50_ms"]
        out["latency_p99_ms"] = s["latency_p99_ms"]
    return out
