"""Measured logs as discovery sees them: named float columns on one 800 Hz time base.

Discovery reads only the measured log (the foundation CSV format, configs/channels.yaml). It never
opens the simulator's ``*.truth.csv`` or ``*.meta.json``: :func:`load_log` refuses such paths, so a
diagnosis can only use what a real logger would have recorded.

The reader is the foundation's ``observer.io.csvlog.read_log`` when it is importable (it validates the
file: missing columns, NaN cells, non-increasing time, gaps, each with file/line/column). Until it
exists, :func:`_read_csv_numpy` reads the same format with numpy and applies the same checks; that
fallback is the single place to delete once the foundation reader lands.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: Columns discovery needs at minimum (a subset of the foundation contract, issue 2).
REQUIRED_COLUMNS: tuple[str, ...] = ("t_s",)

_FORBIDDEN_SUFFIXES: tuple[str, ...] = (".truth.csv", ".meta.json")


class LogError(ValueError):
    """A log that discovery cannot use; the message names the file and what is wrong."""


@dataclass
class LogData:
    """One measured log: ``columns[name]`` are float arrays of equal length, ``t_s`` strictly increasing."""

    columns: dict[str, np.ndarray]
    source: str = "<memory>"
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if "t_s" not in self.columns:
            raise LogError(f"{self.source}: no time column 't_s'")
        n = len(self.columns["t_s"])
        for name, col in self.columns.items():
            col = np.asarray(col, dtype=float)
            if col.shape != (n,):
                raise LogError(f"{self.source}: column {name!r} has {col.shape} samples, t_s has {n}")
            self.columns[name] = col

    @property
    def t_s(self) -> np.ndarray:
        return self.columns["t_s"]

    @property
    def n(self) -> int:
        return len(self.t_s)

    @property
    def fs_hz(self) -> float:
        """Sample rate from the median time step (the logger's 800 Hz for foundation logs)."""
        if self.n < 2:
            raise LogError(f"{self.source}: fewer than 2 samples")
        return float(1.0 / np.median(np.diff(self.t_s)))

    def has(self, *names: str) -> bool:
        return all(n in self.columns for n in names)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise LogError(f"{self.source}: no column {name!r} (have: {', '.join(self.columns)})") from None

    def slice(self, mask_or_slice) -> "LogData":
        """A new LogData with the selected samples (boolean mask or slice) of every column."""
        return LogData({k: v[mask_or_slice] for k, v in self.columns.items()}, source=self.source,
                       meta=dict(self.meta))


def check_not_truth(path: str | Path) -> Path:
    """Refuse the simulator's truth and meta files: discovery sees measured data only."""
    p = Path(path)
    if any(p.name.endswith(s) for s in _FORBIDDEN_SUFFIXES):
        raise LogError(f"{p}: discovery reads measured logs only, never the simulator's truth or meta files")
    return p


def load_log(path: str | Path) -> LogData:
    """Read one measured log in the foundation CSV format (see module docstring)."""
    p = check_not_truth(path)
    if not p.exists():
        raise LogError(f"{p}: no such file")
    try:
        from observer.io.csvlog import read_log  # the foundation reader (issue 2)
    except ImportError:
        return _read_csv_numpy(p)
    return _from_foundation(read_log(p), str(p))


def _from_foundation(obj, source: str) -> LogData:
    """Adapt the foundation reader's return value (a mapping, a structured array or an object with
    ``columns``/``data``) to LogData without copying more than needed."""
    if isinstance(obj, LogData):
        return obj
    if isinstance(obj, dict):
        return LogData({k: np.asarray(v, float) for k, v in obj.items()}, source=source)
    if isinstance(obj, np.ndarray) and obj.dtype.names:
        return LogData({k: np.asarray(obj[k], float) for k in obj.dtype.names}, source=source)
    for attr in ("columns", "data"):
        cols = getattr(obj, attr, None)
        if isinstance(cols, dict):
            return LogData({k: np.asarray(v, float) for k, v in cols.items()}, source=source)
    names = getattr(obj, "names", None) or getattr(obj, "column_names", None)
    values = getattr(obj, "values", None)
    if names is not None and values is not None:
        arr = np.asarray(values, float)
        return LogData({k: arr[:, i] for i, k in enumerate(names)}, source=source)
    raise LogError(f"{source}: observer.io.csvlog.read_log returned {type(obj).__name__}, "
                   "which discovery does not know how to read (update logdata._from_foundation)")


def _read_csv_numpy(path: Path, max_gap_periods: float = 2.0) -> LogData:
    """Temporary reader for the foundation CSV format (header row, numeric cells), with the foundation's
    checks: NaN/non-numeric cells, time strictly increasing, no gap above max_gap_periods."""
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise LogError(f"{path}: empty file") from None
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != len(header):
                raise LogError(f"{path}:{lineno}: {len(row)} cells, header has {len(header)}")
            try:
                vals = [float(c) for c in row]
            except ValueError:
                bad = next(i for i, c in enumerate(row) if not _is_float(c))
                raise LogError(f"{path}:{lineno}: column {header[bad]!r}: not a number: {row[bad]!r}") from None
            if any(v != v for v in vals):
                bad = next(i for i, v in enumerate(vals) if v != v)
                raise LogError(f"{path}:{lineno}: column {header[bad]!r}: NaN")
            rows.append(vals)
    if "t_s" not in header:
        raise LogError(f"{path}: missing column 't_s'")
    arr = np.asarray(rows, dtype=float).reshape(-1, len(header))
    cols = {h: arr[:, i].copy() for i, h in enumerate(header)}
    t = cols["t_s"]
    if len(t) >= 2:
        dt = np.diff(t)
        if np.any(dt <= 0):
            i = int(np.argmax(dt <= 0))
            raise LogError(f"{path}:{i + 3}: column 't_s': time not strictly increasing")
        med = np.median(dt)
        if np.any(dt > max_gap_periods * med * 1.0001):
            i = int(np.argmax(dt > max_gap_periods * med * 1.0001))
            raise LogError(f"{path}:{i + 3}: column 't_s': gap of {dt[i]:.6g} s (> {max_gap_periods} periods)")
    return LogData(cols, source=str(path))


def _is_float(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False

