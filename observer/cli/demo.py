"""``motobs demo [--out DIR] [--json SUMMARY.json]``: simulate a lap, replay it on a virtual CAN bus into the
daemon running the thesis observer, publish and log MCAP, and report RMSE against truth (observer/demo.py)."""
from __future__ import annotations

import sys


def register(sub) -> None:
    p = sub.add_parser("demo", help="simulate a lap, run the thesis observer on a virtual CAN bus, report RMSE")
    p.add_argument("--out", metavar="DIR", default="motobs_demo", help="output directory (default motobs_demo)")
    p.add_argument("--json", metavar="SUMMARY.json", help="also write the summary as JSON")
    p.add_argument("--seed", type=int, default=1, help="simulation seed (default 1)")
    p.add_argument("--laps", type=int, default=1, help="laps to simulate (default 1)")
    p.add_argument("--log", metavar="LOG.csv", help="use this simulated log (with its .truth.csv) instead")
    p.set_defaults(func=_cmd)


def _cmd(args) -> int:
    from observer.demo import format_summary, run_demo, write_json
    if args.laps < 1:
        print("motobs demo: --laps must be >= 1", file=sys.stderr)
        return 2
    try:
        summary = run_demo(args.out, seed=args.seed, laps=args.laps, log=args.log)
    except ImportError as exc:
        print(f"motobs demo: {exc}", file=sys.stderr)
        return 3
    print(format_summary(summary))
    if args.json:
        write_json(args.json, summary)
        print(f"summary: {args.json}")
    return 0
