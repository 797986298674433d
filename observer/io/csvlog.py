"""Reader and writer of the measured-log CSV (the 800 Hz logger export, thesis 6.8).

Format (README "Measured-log CSV format"): one header line of column names, then one row per 800 Hz
sample, comma separated, plain decimal numbers. Required columns are ``t_s`` and every channel of
configs/channels.yaml (any order; extra columns are kept and written back). Slow channels hold their
last value.

The reader is strict and never drops a row. It rejects, naming ``file:line:column``:
a missing or duplicated column, a row with the wrong number of cells, a non-numeric, empty, NaN or
infinite cell, time not strictly increasing, and a time step larger than ``max_gap_periods`` (2)
sample periods. Fast path: ``numpy.loadtxt`` on the whole body; only when that fails (or a check
fails) is the file re-scanned cell by cell to find the exact location.
"""
from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Mapping

import numpy as np

from observer.io.channels import ChannelSet, load_channels


class LogFormatError(ValueError):
    """A measured-log CSV is malformed. str() is ``file:line:column: message``."""

    def __init__(self, path: str | Path, line: int, column: int | None, message: str,
                 column_name: str | None = None):
        self.path = str(path)
        self.line = line
        self.column = column
        self.column_name = column_name
        where = f"{self.path}:{line}" + (f":{column}" if column is not None else "")
        col = f" (column '{column_name}')" if column_name else ""
        super().__init__(f"{where}: {message}{col}")


@dataclass
class LogData:
    """A measured log as column arrays (float64), in file column order."""

    columns: dict[str, np.ndarray]
    path: str = ""
    channels: ChannelSet = field(default_factory=load_channels)

    @property
    def t_s(self) -> np.ndarray:
        return self.columns[self.channels.time_column]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.columns)

    @property
    def extra_columns(self) -> tuple[str, ...]:
        known = set(self.channels.columns)
        return tuple(n for n in self.columns if n not in known)

    @property
    def n_rows(self) -> int:
        return len(self.t_s)

    def __len__(self) -> int:
        return self.n_rows

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def matrix(self, names: tuple[str, ...] | None = None) -> np.ndarray:
        """(n_rows, n) float64 array of the named columns (default: channels in channels.yaml order)."""
        names = self.channels.names if names is None else names
        return np.column_stack([self.columns[n] for n in names]) if names else np.empty((self.n_rows, 0))


def read_log(path: str | Path, channels: ChannelSet | None = None) -> LogData:
    """Read and validate a measured-log CSV; raises LogFormatError naming file, line and column."""
    channels = channels or load_channels()
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise LogFormatError(path, 0, None, f"cannot read: {exc}") from None
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise LogFormatError(path, 1, None, "empty file: expected a header line of column names")
    header = [h.strip() for h in next(csv.reader([lines[0]]))]
    seen: dict[str, int] = {}
    for j, name in enumerate(header):
        if not name:
            raise LogFormatError(path, 1, j + 1, "empty column name in header")
        if name in seen:
            raise LogFormatError(path, 1, j + 1, f"duplicated column (also column {seen[name] + 1})", name)
        seen[name] = j
    for name in channels.columns:
        if name not in seen:
            raise LogFormatError(path, 1, None, f"missing column '{name}' in header "
                                 f"(required: {', '.join(channels.columns)})")
    ncol = len(header)
    body_lines = lines[1:]
    # Blank lines at the end are not rows; a blank line inside the data is an error (a dropped row).
    while body_lines and not body_lines[-1].strip():
        body_lines.pop()
    if not body_lines:
        raise LogFormatError(path, 2, None, "no data rows after the header")
    data = _parse_fast(body_lines, ncol)
    if data is None:
        _locate_bad_cell(path, body_lines, header)  # raises
        raise LogFormatError(path, 2, None, "unparseable data")  # not reached
    finite = np.isfinite(data)
    if not finite.all():
        r, c = np.argwhere(~finite)[0]
        raise LogFormatError(path, int(r) + 2, int(c) + 1, f"not a finite number: {data[r, c]!r}", header[c])
    tcol = seen[channels.time_column]
    t = data[:, tcol]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        r = int(bad[0]) + 1
        raise LogFormatError(path, r + 2, tcol + 1, f"time not strictly increasing: {t[r]!r} after {t[r - 1]!r}",
                             channels.time_column)
    max_gap = channels.max_gap_periods * channels.period_s * (1.0 + 1e-6)
    gaps = np.flatnonzero(dt > max_gap)
    if gaps.size:
        r = int(gaps[0]) + 1
        raise LogFormatError(path, r + 2, tcol + 1,
                             f"time gap of {dt[r - 1]:.6g} s after t = {t[r - 1]!r} is more than "
                             f"{channels.max_gap_periods:g} sample periods ({channels.period_s:.6g} s)",
                             channels.time_column)
    columns = {name: np.ascontiguousarray(data[:, j]) for j, name in enumerate(header)}
    return LogData(columns=columns, path=str(path), channels=channels)


def _parse_fast(body_lines: list[str], ncol: int) -> np.ndarray | None:
    try:
        with_warnings = np.loadtxt(io.StringIO("\n".join(body_lines)), delimiter=",", dtype=np.float64,
                                   ndmin=2, comments=None)
    except ValueError:
        return None
    if with_warnings.shape != (len(body_lines), ncol):
        return None  # loadtxt skipped a blank line or the widths differ: locate it exactly
    return with_warnings


def _locate_bad_cell(path: Path, body_lines: list[str], header: list[str]) -> None:
    ncol = len(header)
    for i, row in enumerate(csv.reader(body_lines)):
        line = i + 2
        if len(row) != ncol:
            what = "blank line (a row is missing)" if not row else f"{len(row)} cells, header has {ncol}"
            raise LogFormatError(path, line, None, f"wrong number of cells: {what}")
        for j, cell in enumerate(row):
            try:
                float(cell)
            except ValueError:
                raise LogFormatError(path, line, j + 1, f"not a number: {cell!r}", header[j]) from None


def write_log(path: str | Path, columns: Mapping[str, np.ndarray], channels: ChannelSet | None = None) -> None:
    """Write a measured-log CSV: ``t_s``, the channels in channels.yaml order, then extra columns.

    All required columns must be present and of equal length; the result must pass ``read_log``.
    """
    channels = channels or load_channels()
    missing = [n for n in channels.columns if n not in columns]
    if missing:
        raise ValueError(f"{path}: cannot write log, missing columns: {', '.join(missing)}")
    order = list(channels.columns) + [n for n in columns if n not in channels.columns]
    arrays = [np.asarray(columns[n], dtype=np.float64).reshape(-1) for n in order]
    n = len(arrays[0])
    for name, a in zip(order, arrays):
        if len(a) != n:
            raise ValueError(f"{path}: column '{name}' has {len(a)} rows, '{order[0]}' has {n}")
    # integers (gear) as integers when they are whole numbers; everything else with 12 significant digits
    fmt = ["%d" if np.all(a == np.round(a)) and name == "gear" else "%.12g" for name, a in zip(order, arrays)]
    data = np.column_stack(arrays) if n else np.empty((0, len(order)))
    with open(path, "w", newline="") as fh:
        fh.write(",".join(order) + "\n")
        np.savetxt(fh, data, fmt=fmt, delimiter=",")


def iter_rows(log: LogData) -> Iterator[dict[str, float]]:
    """Rows as dicts (slow; for inspection and tests)."""
    names = log.names
    for i in range(log.n_rows):
        yield {n: float(log.columns[n][i]) for n in names}
