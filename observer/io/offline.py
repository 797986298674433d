"""Run an observer core over a measured log without a bus, seeing exactly what the daemon sees.

``iter_samples(log)`` goes through the real path (encode_log -> frames with wire timestamps ->
TickAssembler), so values are quantised to the DBC resolution and slow channels are fresh only on
the ticks their frames are sent, just as in ``motobs run``; it is deterministic and much faster
than a bus. ``run_offline(log, core)`` collects the estimates as column arrays.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterator

import numpy as np

from observer.api import ESTIMATE_NAMES, ObserverCore, Sample
from observer.io.assembly import TickAssembler
from observer.io.csvlog import LogData, read_log
from observer.io.layout import LoggerLayout, logger_layout
from observer.io.replay import encode_log, iter_messages


def iter_samples(log: LogData | str | Path, layout: LoggerLayout | None = None) -> Iterator[Sample]:
    """Samples of a log as the daemon assembles them (quantised, with fresh masks and flags)."""
    log = log if isinstance(log, LogData) else read_log(log)
    layout = layout or logger_layout()
    asm = TickAssembler(layout)
    for msg in iter_messages(encode_log(log, layout)):
        yield from asm.push(msg)
    yield from asm.flush()


def run_offline(log: LogData | str | Path, core: ObserverCore, *, reset: bool = True) -> dict[str, np.ndarray]:
    """Step core over every sample; returns {"t_s", "tick", every estimate key seen} as float arrays."""
    if reset:
        core.reset()
    t, ticks, rows = [], [], []
    for sample in iter_samples(log):
        est = core.step(sample)
        t.append(sample.t_s)
        ticks.append(sample.tick)
        rows.append(est)
    keys = list(ESTIMATE_NAMES) + sorted({k for r in rows for k in r} - set(ESTIMATE_NAMES))
    out = {"t_s": np.array(t, dtype=float), "tick": np.array(ticks, dtype=float)}
    for k in keys:
        out[k] = np.array([float(r.get(k, np.nan)) for r in rows], dtype=float)
    return out
