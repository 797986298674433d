"""``motobs estimate LOG.csv --out EST.csv [--mcap EST.mcap] [--config CFG]``: the thesis observer
(observer/estimator/thesis_observer.py) over a measured log, offline.

EST.csv columns: ``t_s``, the simulator's truth column names for every estimated quantity
(speed_mps, roll_rad, yaw_rad, x_m, y_m, steer_rad, fx/fy/fz front and rear, slip angles and slip
ratios), ``tc_torque_reduction_nm, abs_front_factor, abs_rear_factor``, the other estimates (Fy/Fz,
camber thrust and slip-generated Fy, suspension, model wheel speeds, steering torque, rider offset)
and the innovations ``innov_<c>, innov_var_<c>, nis_<c>, innov_used_<c>`` for c in fork, swingarm,
wx, wy, wz, wheel_front, wheel_rear, roll (units of the C-matrix rows: m, rad, rad/s). Rows before the
observer starts (first wheel-speed pulse) are NaN.

--mcap also writes /observer/estimate (every output) and /observer/tc_abs per tick, JSON as the daemon.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np


def register(sub) -> None:
    p = sub.add_parser("estimate", help="run the thesis observer over a measured log (offline)")
    p.add_argument("log", metavar="LOG.csv", help="measured log (configs/channels.yaml format)")
    p.add_argument("--out", metavar="EST.csv", required=True, help="estimate CSV to write")
    p.add_argument("--mcap", metavar="EST.mcap", help="also log the estimates to MCAP")
    p.add_argument("--config", metavar="CFG", help="observer YAML (default configs/observer.yaml)")
    p.set_defaults(func=_cmd)


def write_estimates(path: str | Path, est: dict[str, np.ndarray]) -> None:
    """CSV with a header; t_s at 1 us, the rest to 9 significant digits, NaN as 'nan'."""
    names = list(est)
    data = np.column_stack([np.asarray(est[n], float) for n in names])
    fmt = ["%.6f"] + ["%.9g"] * (len(names) - 1)
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt=fmt)


def write_mcap(path: str | Path, est: dict[str, np.ndarray]) -> int:
    from observer.api import ESTIMATE_NAMES
    from observer.io.mcap_log import TOPIC_ESTIMATE, TOPIC_TC_ABS, McapLogger, json_schema, to_json
    tc = ("tc_torque_reduction_nm", "abs_front_factor", "abs_rear_factor")
    names = [n for n in est if n != "t_s"]
    with McapLogger(path) as log:
        ce = log.add_topic(TOPIC_ESTIMATE, json_schema("motobs.Estimate", ("t_s", "tick") + ESTIMATE_NAMES, ("tick",)))
        ct = log.add_topic(TOPIC_TC_ABS, json_schema("motobs.TcAbs", ("t_s", "tick") + tc, ("tick",)))
        t = np.asarray(est["t_s"], float)
        cols = np.column_stack([np.asarray(est[n], float) for n in names])
        i_tc = [names.index(n) for n in tc]
        for k in range(len(t)):
            if not np.isfinite(cols[k, 0]):
                continue
            row = cols[k].tolist()
            payload = {"t_s": float(t[k]), "tick": k}
            payload.update(zip(names, row))
            log.log_json(ce, float(t[k]), to_json(payload))
            log.log_json(ct, float(t[k]), to_json({"t_s": float(t[k]), "tick": k,
                                                   **{n: row[i] for n, i in zip(tc, i_tc)}}))
        return log.messages


def _cmd(args) -> int:
    from observer.estimator.thesis_observer import ThesisObserver
    from observer.io.csvlog import LogFormatError, read_log
    try:
        log = read_log(args.log)
    except (LogFormatError, OSError) as exc:
        print(f"motobs estimate: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    core = ThesisObserver(args.config)
    t1 = time.perf_counter()
    est = core.run_log(log)
    t2 = time.perf_counter()
    write_estimates(args.out, est)
    n = len(est["t_s"])
    log_s = float(est["t_s"][-1] - est["t_s"][0]) if n > 1 else 0.0
    print(f"estimates: {args.out} ({n} ticks, {log_s:.1f} s of log; start-up {t1 - t0:.1f} s, "
          f"run {t2 - t1:.2f} s = {log_s / max(t2 - t1, 1e-9):.0f}x real time)")
    if args.mcap:
        m = write_mcap(args.mcap, est)
        print(f"mcap: {args.mcap} ({m} messages)")
    return 0
