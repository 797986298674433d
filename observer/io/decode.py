"""Decode a CAN frame log (candump -L, or any can.LogReader format: .asc, .blf, .csv, .trc, ...)
back into the measured-log CSV, with the same tick assembly as the daemon.

Output rows start at the first tick where every channel has been received once (a frame log cut
from a running bus starts before the first GPS fix); the number of skipped leading ticks is in
the summary. Column ``sample_flags`` (extra column, observer.api FLAG_* bits) marks ticks with a
missing or late frame; their non-fresh channels hold the last received value.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable, Iterator

import can
import numpy as np

from observer.io.assembly import AssemblyCounters, TickAssembler
from observer.io.csvlog import write_log
from observer.io.dbc import cached_codec, observer_dbc_path
from observer.io.layout import LoggerLayout, logger_layout


class FrameLogError(ValueError):
    """A frame log cannot be read; str() names the file (and line where the reader says)."""


def decode_messages(messages: Iterable[can.Message], layout: LoggerLayout | None = None, *,
                    late_after_s: float = 0.001, idle_close_s: float = 0.005
                    ) -> tuple[dict[str, np.ndarray], AssemblyCounters, int]:
    """Frames -> (CSV columns, counters, leading ticks skipped before every channel was seen)."""
    layout = layout or logger_layout()
    ignore = set(cached_codec(str(observer_dbc_path())).by_id)
    asm = TickAssembler(layout, late_after_s=late_after_s, idle_close_s=idle_close_s, ignore_ids=ignore)
    t, rows, flags = [], [], []
    for msg in messages:
        for s in asm.push(msg):
            t.append(s.t_s)
            rows.append(s.values)
            flags.append(s.flags)
    for s in asm.flush():
        t.append(s.t_s)
        rows.append(s.values)
        flags.append(s.flags)
    ch = layout.channels
    data = np.array(rows) if rows else np.empty((0, len(ch)))
    complete = np.flatnonzero(~np.isnan(data).any(axis=1)) if len(data) else np.array([], dtype=int)
    skip = int(complete[0]) if complete.size else len(data)
    cols: dict[str, np.ndarray] = {ch.time_column: np.array(t[skip:], dtype=np.float64)}
    for j, name in enumerate(ch.names):
        cols[name] = data[skip:, j]
    cols["sample_flags"] = np.array(flags[skip:], dtype=np.float64)
    return cols, asm.counters, skip


_CANDUMP = re.compile(r"^\((?P<ts>\d+(?:\.\d+)?)\)\s+(?P<chan>\S+)\s+(?P<id>[0-9A-Fa-f]{1,8})"
                      r"#(?P<fd>#[0-9A-Fa-f])?(?P<data>R\d?|[0-9A-Fa-f]*)(?:\s+[RT])?\s*$")
_CAN_ERR_FLAG = 0x20000000


def read_candump(path: str | Path) -> Iterator[can.Message]:
    """Frames of a candump -L log; a malformed line raises FrameLogError naming file and line."""
    path = Path(path)
    with open(path) as fh:
        for lineno, line in enumerate(fh, 1):
            if not line.strip():
                continue
            m = _CANDUMP.match(line)
            if not m:
                raise FrameLogError(f"{path}:{lineno}: not a candump -L line: {line.strip()[:60]!r}")
            ident_text, data = m["id"], m["data"]
            ident = int(ident_text, 16)
            if data.startswith("R"):
                yield can.Message(timestamp=float(m["ts"]), arbitration_id=ident, is_extended_id=len(ident_text) > 3,
                                  is_remote_frame=True, channel=m["chan"])
                continue
            if len(data) % 2:
                raise FrameLogError(f"{path}:{lineno}: odd number of hex digits in data {data!r}")
            payload = bytes.fromhex(data)
            if ident & _CAN_ERR_FLAG and len(ident_text) == 8:
                yield can.Message(timestamp=float(m["ts"]), is_error_frame=True, data=payload, channel=m["chan"])
                continue
            if len(payload) > (64 if m["fd"] else 8):
                raise FrameLogError(f"{path}:{lineno}: {len(payload)} data bytes")
            yield can.Message(timestamp=float(m["ts"]), arbitration_id=ident, is_extended_id=len(ident_text) > 3,
                              data=payload, dlc=len(payload), is_fd=bool(m["fd"]), channel=m["chan"])


def read_frame_log(path: str | Path) -> Iterable[can.Message]:
    """Frames of a log file: candump -L (.log) by our line-checked reader, others by can.LogReader."""
    path = Path(path)
    if not path.is_file():
        raise FrameLogError(f"{path}: frame log not found")
    if path.suffix.lower() == ".log":
        return read_candump(path)
    try:
        return can.LogReader(str(path))
    except ValueError as exc:
        raise FrameLogError(f"{path}: unsupported frame log format ({exc})") from None


def decode_file(path: str | Path, out: str | Path) -> dict:
    """Decode a frame log file into a measured-log CSV; returns a summary dict."""
    try:
        cols, counters, skip = decode_messages(read_frame_log(path))
    except FrameLogError:
        raise
    except Exception as exc:  # a malformed line inside the log
        raise FrameLogError(f"{path}: cannot read frame log: {exc}") from None
    n = len(cols["t_s"])
    if n == 0:
        raise FrameLogError(f"{path}: no complete logger tick found (no LOG_TICK frames, or a channel never arrived)")
    write_log(out, cols)
    d = counters.as_dict()
    d.update(rows=n, leading_ticks_skipped=skip)
    return d
