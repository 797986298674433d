"""Writers for a simulation's three files:

    PATH.csv        the measured log, foundation format (observer.io.csvlog.write_log, configs/channels.yaml)
    PATH.truth.csv  truth states and forces at the log's 800 Hz ticks; the observer's estimates use the
                    same column names (TRUTH_COLUMNS first, then any extra truth columns given)
    PATH.meta.json  scenario, track, seed, effects, rates, versions

Forces are the tyre forces from the road in each tyre's contact frame, MF 6.2 ISO-W (ARCHITECTURE.md),
N; slip angles rad, slip ratios -, as the tyre module defines them. ``lap`` counts from 0 at the start.
"""
from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Mapping

import numpy as np

from observer.io.csvlog import write_log

TRUTH_COLUMNS: tuple[str, ...] = (
    "t_s", "speed_mps", "roll_rad", "yaw_rad", "x_m", "y_m", "steer_rad",
    "fx_front_n", "fy_front_n", "fz_front_n", "fx_rear_n", "fy_rear_n", "fz_rear_n",
    "slip_angle_front_rad", "slip_angle_rear_rad", "slip_ratio_front", "slip_ratio_rear", "lap",
)


def output_paths(out_csv: str | Path) -> dict[str, Path]:
    """PATH.csv -> {'measured': PATH.csv, 'truth': PATH.truth.csv, 'meta': PATH.meta.json}."""
    p = Path(out_csv)
    if p.suffix.lower() != ".csv":
        raise ValueError(f"--out must name a .csv file, got '{p}'")
    stem = p.with_suffix("")
    return {"measured": p, "truth": Path(f"{stem}.truth.csv"), "meta": Path(f"{stem}.meta.json")}


def write_measured(path: str | Path, columns: Mapping[str, np.ndarray]) -> None:
    write_log(path, columns)


def write_truth(path: str | Path, columns: Mapping[str, np.ndarray]) -> None:
    missing = [c for c in TRUTH_COLUMNS if c not in columns]
    if missing:
        raise ValueError(f"{path}: truth is missing columns: {', '.join(missing)}")
    order = list(TRUTH_COLUMNS) + [c for c in columns if c not in TRUTH_COLUMNS]
    arrays = [np.asarray(columns[c], dtype=float).reshape(-1) for c in order]
    n = len(arrays[0])
    for c, a in zip(order, arrays):
        if len(a) != n:
            raise ValueError(f"{path}: truth column '{c}' has {len(a)} rows, 't_s' has {n}")
        if not np.all(np.isfinite(a)):
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            raise ValueError(f"{path}: truth column '{c}' is not finite at row {i + 2}")
    t = arrays[0]
    if n > 1 and np.any(np.diff(t) <= 0):
        raise ValueError(f"{path}: truth 't_s' is not strictly increasing")
    fmt = ["%.6f"] + ["%d" if c == "lap" else "%.9g" for c in order[1:]]
    with open(path, "w", newline="") as fh:
        fh.write(",".join(order) + "\n")
        np.savetxt(fh, np.column_stack(arrays) if n else np.empty((0, len(order))), fmt=fmt, delimiter=",")


def sample_rate_hz(t_s) -> float | None:
    """Rate of a time column from its median step (None for fewer than two samples)."""
    t = np.asarray(t_s, dtype=float).reshape(-1)
    if len(t) < 2:
        return None
    return float(1.0 / np.median(np.diff(t)))


def write_meta(path: str | Path, *, scenario: str, track: str, seed: int, effects: list, laps: int | None = None,
               log_rate_hz: float | None = None, truth_rate_hz: float | None = None,
               extra: Mapping | None = None) -> dict:
    """log_rate_hz, truth_rate_hz: the rates of PATH.csv and PATH.truth.csv (write_simulation measures
    them from the files' t_s columns)."""
    meta = {
        "scenario": scenario,
        "track": track,
        "seed": int(seed),
        "laps": laps,
        "effects": [e.to_json() if hasattr(e, "to_json") else e for e in effects],
        "effect_strings": [e.to_string() if hasattr(e, "to_string") else str(e) for e in effects],
        "log_rate_hz": None if log_rate_hz is None else round(log_rate_hz, 6),
        "truth_rate_hz": None if truth_rate_hz is None else round(truth_rate_hz, 6),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }
    if extra:
        meta.update(extra)
    Path(path).write_text(json.dumps(meta, indent=2, sort_keys=False) + "\n")
    return meta


def write_simulation(out_csv: str | Path, measured: Mapping[str, np.ndarray], truth: Mapping[str, np.ndarray],
                     **meta) -> dict[str, Path]:
    paths = output_paths(out_csv)
    write_measured(paths["measured"], measured)
    write_truth(paths["truth"], truth)
    write_meta(paths["meta"], log_rate_hz=sample_rate_hz(measured["t_s"]),
               truth_rate_hz=sample_rate_hz(truth["t_s"]), **meta)
    return paths
