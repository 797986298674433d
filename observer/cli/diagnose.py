"""`motobs diagnose`: find what the model gets wrong in measured logs, name the cause, measure the gain.

    motobs diagnose LOG.csv [LOG2.csv ...] [--config CFG] --json OUT.json [--report DIR]
                    [--estimates EST.csv ...] [--no-observer]
    motobs diagnose --list-causes

Reads only measured logs in the foundation format (never *.truth.csv or *.meta.json). CFG is the
discovery configuration (default configs/discovery/diagnose.yaml: nominal values and thresholds).
"""
from __future__ import annotations

import sys


def register(sub) -> None:
    p = sub.add_parser("diagnose", help="find departures from the model in measured logs and name their cause")
    p.add_argument("logs", nargs="*", metavar="LOG.csv", help="measured logs (foundation CSV format)")
    p.add_argument("--config", metavar="CFG", help="discovery config (default configs/discovery/diagnose.yaml)")
    p.add_argument("--json", metavar="OUT.json", help="write the verdict and findings as JSON")
    p.add_argument("--report", metavar="DIR", help="write a Markdown report with PNG plots into DIR")
    p.add_argument("--list-causes", action="store_true", help="print the cause library and exit")
    p.add_argument("--thesis-tyre-example", action="store_true",
                   help="run the thesis's 5.4.1 tyre case (initial vs tuned tyres, golden-section refit) and exit")
    p.add_argument("--estimates", nargs="+", metavar="EST.csv",
                   help="observer estimate CSVs (motobs estimate --out), one per log: use their innovations")
    p.add_argument("--no-observer", action="store_true",
                   help="score log-only causes only (do not run the observer for innovations)")
    p.set_defaults(func=_cmd)


def _cmd(args) -> int:
    from observer.discovery.causes import list_causes
    if args.list_causes:
        sys.stdout.write(list_causes())
        return 0
    if args.thesis_tyre_example:
        return _tyre_example(args)
    if not args.logs:
        print("motobs diagnose: give at least one LOG.csv (or --list-causes)", file=sys.stderr)
        return 2
    if not args.json and not args.report:
        print("motobs diagnose: give --json OUT.json and/or --report DIR", file=sys.stderr)
        return 2
    from observer.config import ConfigError
    from observer.discovery.logdata import LogError
    from observer.discovery.pipeline import diagnose_files
    from observer.discovery.report import write_json, write_markdown
    try:
        diag = diagnose_files(args.logs, args.config, use_observer=not args.no_observer,
                              estimates=args.estimates)
    except (LogError, ConfigError, ValueError, OSError) as exc:
        print(f"motobs diagnose: {exc}", file=sys.stderr)
        return 1
    d = diag.as_dict()
    if args.json:
        write_json(diag, args.json)
    if args.report:
        path = write_markdown(diag, args.report)
        print(f"report: {path}")
    print(f"verdict: {d['verdict']}")
    for f in d["findings"]:
        p = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                      for k, v in f["parameters"].items() if k != "lines")
        g = f["gain"]
        print(f"  {f['cause']:<22} confidence {f['confidence']:.3f}  {p}  held-out RMSE "
              f"{g['before']:.4g} -> {g['after']:.4g} {g.get('unit', '')}")
    for u in d["unexplained"][:3]:
        print(f"  unexplained: {u['channel']} {u['domain']} {u['value']:.4g} {u['unit']}: {u['description']}")
    return 0


def _tyre_example(args) -> int:
    import json
    from observer.discovery.tyre_tuning import thesis_tyre_case
    r = thesis_tyre_case()
    print("5.4.1 at steady-turn level: model on the initial tyres (Tables 5.1-5.4), 'measured' bike on the tuned")
    print(f"  signature: steer error vs roll, F = {r.signature_f:.1f}, p = {r.signature_p:.2g}")
    print(f"  held-out steer RMSE {r.rmse_before_deg:.3f} -> {r.rmse_after_deg:.3f} deg, fit % {r.fit_before_pct:.1f} -> "
          f"{r.fit_after_pct:.1f}, confidence {r.gain.confidence:.3f}, p {r.gain.p_value:.3g}")
    for k, v in r.parameters_after.items():
        print(f"  {k:<12} {r.parameters_before[k]:>9.4g} -> {v:>9.4g}")
    if args.report:
        from pathlib import Path
        from observer.discovery.tyre_tuning import plot_steer_vs_roll
        Path(args.report).mkdir(parents=True, exist_ok=True)
        plot_steer_vs_roll(r, Path(args.report) / "steer_vs_roll.png")
        print(f"  plot: {Path(args.report) / 'steer_vs_roll.png'}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rmse_before_deg": r.rmse_before_deg, "rmse_after_deg": r.rmse_after_deg,
                       "confidence": r.gain.confidence, "p_value": r.gain.p_value,
                       "parameters_before": r.parameters_before, "parameters_after": r.parameters_after}, fh, indent=2)
    return 0
