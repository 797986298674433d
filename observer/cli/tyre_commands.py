"""``motobs tyre eval`` and ``motobs tyre plot``: the MF 6.2 tyre model from the command line.

    motobs tyre eval --tir FILE.tir --in IN.csv --out OUT.csv [--mode 221] [--extra]
    motobs tyre plot --tir FILE.tir --out DIR [--fz 1500]

IN.csv columns (header row, any order, extra columns passed through): fz_n, kappa, alpha_rad,
gamma_rad, vx_mps and optionally pressure_pa (absent, empty or 0: the file's INFLPRES).
OUT.csv = IN's columns + fx_n, fy_n, mx_nm, my_nm, mz_nm, kxk_n, kya_n_per_rad, sigmax_m, sigmay_m
(``--extra`` adds mux, muy, trail_m, mzr_nm, re_m). ISO-W signs (observer/tyre/conventions.py).
Mode 221 = MFeval useMode 221 (no limits); the default 121 applies the .tir limits.
"""
from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np

INPUT_COLUMNS = ("fz_n", "kappa", "alpha_rad", "gamma_rad", "vx_mps")
OPTIONAL_COLUMNS = ("pressure_pa",)
OUTPUT_COLUMNS = (("fx_n", "fx"), ("fy_n", "fy"), ("mx_nm", "mx"), ("my_nm", "my"), ("mz_nm", "mz"),
                  ("kxk_n", "kxk"), ("kya_n_per_rad", "kya"), ("sigmax_m", "sigmax"), ("sigmay_m", "sigmay"))
EXTRA_COLUMNS = (("mux", "mux"), ("muy", "muy"), ("trail_m", "t"), ("mzr_nm", "mzr"), ("re_m", "re"))


class TyreCsvError(ValueError):
    pass


def read_inputs(path: str | Path) -> tuple[list[str], list[list[str]], dict[str, np.ndarray]]:
    """Header, raw rows and float columns of an input CSV; errors name file, line and column."""
    path = Path(path)
    try:
        fh = path.open(newline="")
    except OSError as exc:
        raise TyreCsvError(f"{path}: cannot read ({exc.strerror})") from exc
    with fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            raise TyreCsvError(f"{path}: empty file, expected a header row with {', '.join(INPUT_COLUMNS)}")
        header = [h.strip() for h in header]
        missing = [c for c in INPUT_COLUMNS if c not in header]
        if missing:
            raise TyreCsvError(f"{path}:1: missing column(s) {', '.join(missing)} (have {', '.join(header)})")
        rows = [r for r in reader if any(cell.strip() for cell in r)]
    cols: dict[str, np.ndarray] = {}
    for name in INPUT_COLUMNS + OPTIONAL_COLUMNS:
        if name not in header:
            continue
        j = header.index(name)
        values = np.empty(len(rows))
        for i, row in enumerate(rows):
            text = row[j].strip() if j < len(row) else ""
            if text == "" and name in OPTIONAL_COLUMNS:
                values[i] = 0.0
                continue
            try:
                values[i] = float(text)
            except ValueError:
                raise TyreCsvError(f"{path}:{i + 2}: column {name}: not a number: {text!r}") from None
            if not math.isfinite(values[i]):
                raise TyreCsvError(f"{path}:{i + 2}: column {name}: not finite: {text!r}")
        cols[name] = values
    return header, rows, cols


def _cmd_eval(args) -> int:
    from observer.tyre.mf62 import mf62_steady
    from observer.tyre.params import load_tir
    try:
        params = load_tir(args.tir)
        header, rows, cols = read_inputs(args.inp)
        result = mf62_steady(params, cols["fz_n"], cols["kappa"], cols["alpha_rad"], cols["gamma_rad"],
                             cols["vx_mps"], cols.get("pressure_pa"), mode=args.mode)
    except (ValueError, FileNotFoundError) as exc:
        print(f"motobs tyre eval: {exc}", file=sys.stderr)
        return 2
    outputs = OUTPUT_COLUMNS + (EXTRA_COLUMNS if args.extra else ())
    with open(args.out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header + [name for name, _ in outputs])
        for i, row in enumerate(rows):
            w.writerow(list(row) + [repr(float(result[key][i])) for _, key in outputs])
    print(f"{args.out}: {len(rows)} points, mode {args.mode}, {params.path}")
    return 0


def _cmd_plot(args) -> int:
    from observer.tyre.params import load_tir
    from observer.tyre.plot import plot_all
    try:
        params = load_tir(args.tir)
    except (ValueError, FileNotFoundError) as exc:
        print(f"motobs tyre plot: {exc}", file=sys.stderr)
        return 2
    for path in plot_all(params, args.out, fz_n=args.fz, vx_mps=args.vx):
        print(path)
    return 0


def register(sub) -> None:
    p = sub.add_parser("tyre", help="MF 6.2 tyre model: evaluate a .tir file on a CSV, plot its curves")
    tsub = p.add_subparsers(dest="tyre_command", metavar="SUBCOMMAND")
    e = tsub.add_parser("eval", help="steady-state forces/moments for each row of a CSV")
    e.add_argument("--tir", required=True, help="tyre property file (.tir)")
    e.add_argument("--in", dest="inp", required=True, metavar="IN.csv",
                   help="columns fz_n, kappa, alpha_rad, gamma_rad, vx_mps[, pressure_pa]")
    e.add_argument("--out", required=True, metavar="OUT.csv",
                   help="IN's columns + fx_n, fy_n, mx_nm, my_nm, mz_nm, kxk_n, kya_n_per_rad, sigmax_m, "
                        "sigmay_m (ISO-W)")
    e.add_argument("--mode", type=int, default=121,
                   help="MFeval useMode: 121 (default, .tir limits) or 221 (no limits, as the MFeval vectors)")
    e.add_argument("--extra", action="store_true", help="also write mux, muy, trail_m, mzr_nm, re_m")
    e.set_defaults(func=_cmd_eval)
    pl = tsub.add_parser("plot", help="PNGs of Fx(kappa), Fy(alpha) at several cambers, camber thrust, Mz and trail")
    pl.add_argument("--tir", required=True, help="tyre property file (.tir)")
    pl.add_argument("--out", required=True, metavar="DIR", help="directory for the PNGs (created if absent)")
    pl.add_argument("--fz", type=float, default=1500.0, help="vertical load for the Fy/Mz plots, N (Fig. 5.7: 1500)")
    pl.add_argument("--vx", type=float, default=20.0, help="forward speed, m/s")
    pl.set_defaults(func=_cmd_plot)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])
