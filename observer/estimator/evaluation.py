"""Estimates against simulator truth: RMSE per quantity and the issue-7 acceptance ratios.

Both tables carry the truth column names (firmware_sim/outputs.py TRUTH_COLUMNS); the estimate is put
on the truth's time base by nearest tick (both are 800 Hz logger ticks). A warm-up at the start
(the observer starts from the first sample's wheel speed, upright, heading unknown until the GPS course)
is left out.

    rmse[q]        sqrt(mean((est - truth)^2)) for every shared quantity
    fz_*_rel       rmse(Fz) / mean(truth Fz)            (target <= 0.05)
    fy_*_rel       rmse(Fy) / rms(truth Fy)             (target <= 0.10)
    drift          per lap: mean error of roll and speed (no drift: no trend over laps), and the
                   lap's sample count n (the log ends a few samples into the next lap)
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

QUANTITIES = ("speed_mps", "roll_rad", "yaw_rad", "steer_rad", "fx_front_n", "fy_front_n", "fz_front_n",
              "fx_rear_n", "fy_rear_n", "fz_rear_n", "slip_angle_front_rad", "slip_angle_rear_rad",
              "slip_ratio_front", "slip_ratio_rear")

TARGETS = {"speed_mps": 0.3, "roll_deg": 1.0, "fz_front_rel": 0.05, "fz_rear_rel": 0.05, "fy_front_rel": 0.10,
           "fy_rear_rel": 0.10, "slip_angle_front_deg": 0.3, "slip_angle_rear_deg": 0.3}


def align(est: Mapping[str, np.ndarray], truth: Mapping[str, np.ndarray]) -> np.ndarray:
    """Index into est rows for every truth row (nearest t_s)."""
    te = np.asarray(est["t_s"], float)
    tt = np.asarray(truth["t_s"], float)
    i = np.clip(np.searchsorted(te, tt), 1, len(te) - 1)
    left = np.abs(tt - te[i - 1]) <= np.abs(te[i] - tt)
    return np.where(left, i - 1, i)


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def compare(est: Mapping[str, np.ndarray], truth: Mapping[str, np.ndarray], warmup_s: float = 2.0) -> dict:
    """{"rmse": {quantity: value}, "metrics": {acceptance metric: value}, "targets", "pass", "n"}."""
    idx = align(est, truth)
    tt = np.asarray(truth["t_s"], float)
    keep = tt >= tt[0] + warmup_s
    rmse: dict[str, float] = {}
    err: dict[str, np.ndarray] = {}
    for q in QUANTITIES:
        if q not in est or q not in truth:
            continue
        e = np.asarray(est[q], float)[idx][keep] - np.asarray(truth[q], float)[keep]
        if q == "yaw_rad":
            e = _wrap(e)
        err[q] = e
        rmse[q] = float(np.sqrt(np.nanmean(e * e)))
    m: dict[str, float] = {}
    if "speed_mps" in rmse:
        m["speed_mps"] = rmse["speed_mps"]
    if "roll_rad" in rmse:
        m["roll_deg"] = math.degrees(rmse["roll_rad"])
    for w in ("front", "rear"):
        tz = np.asarray(truth[f"fz_{w}_n"], float)[keep]
        ty = np.asarray(truth[f"fy_{w}_n"], float)[keep]
        if f"fz_{w}_n" in rmse:
            m[f"fz_{w}_rel"] = rmse[f"fz_{w}_n"] / float(np.mean(tz))
        if f"fy_{w}_n" in rmse:
            m[f"fy_{w}_rel"] = rmse[f"fy_{w}_n"] / float(np.sqrt(np.mean(ty * ty)))
        if f"slip_angle_{w}_rad" in rmse:
            m[f"slip_angle_{w}_deg"] = math.degrees(rmse[f"slip_angle_{w}_rad"])
    if "x_m" in est and "x_m" in truth:
        dx = np.asarray(est["x_m"], float)[idx][keep] - np.asarray(truth["x_m"], float)[keep]
        dy = np.asarray(est["y_m"], float)[idx][keep] - np.asarray(truth["y_m"], float)[keep]
        d = np.hypot(dx, dy)
        m["position_rmse_m"] = float(np.sqrt(np.mean(d * d)))
        m["position_max_m"] = float(np.max(d))
    laps = {}
    if "lap" in truth:
        lap = np.asarray(truth["lap"], float)[keep]
        for L in np.unique(lap):
            sel = lap == L
            laps[int(L)] = {q: float(np.nanmean(err[q][sel])) for q in ("speed_mps", "roll_rad") if q in err}
            laps[int(L)].update({f"{q}_rmse": float(np.sqrt(np.nanmean(err[q][sel] ** 2)))
                                 for q in ("speed_mps", "roll_rad") if q in err})
            laps[int(L)]["n"] = int(sel.sum())
    ok = {k: (m[k] <= v) for k, v in TARGETS.items() if k in m}
    return {"rmse": rmse, "metrics": m, "targets": dict(TARGETS), "pass": ok, "laps": laps,
            "n": int(keep.sum())}


def read_csv_columns(path) -> dict[str, np.ndarray]:
    """Numeric CSV with a header row -> column arrays (truth files, estimate files)."""
    with open(path) as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}
