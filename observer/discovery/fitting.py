"""Parameter re-estimation: golden-section search as the thesis used it (5.4.1), and a robust line fit.

5.4.1: each lateral-force tyre parameter was tuned by golden-section minimisation of the weighted
steering, front- and rear-suspension error, with a bracket of 0.5 to 1.5 times the initial value, a
tolerance of 0.05 and six passes (front pDy1: bracket 0.725..2.175 -> 1.671).

:func:`golden_section` reproduces that search. A "pass" is one reduction of the bracket by the
golden ratio 1/phi = 0.618 (one new function evaluation after the first two); the search stops after
``passes`` reductions or when the bracket is narrower than ``tol`` (absolute, in parameter units),
whichever comes first. Six passes from a 1.45-wide bracket leave 1.45 * 0.618^6 = 0.081. The returned
x is the best point evaluated. f must be unimodal on the bracket for the result to be its minimum.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

INV_PHI = (np.sqrt(5.0) - 1.0) / 2.0   # 0.6180...


@dataclass
class GoldenResult:
    x: float
    fx: float
    lo: float
    hi: float
    passes: int
    evaluations: int
    history: list[tuple[float, float]] = field(default_factory=list)   # (x, f(x)) in evaluation order


def golden_section(f: Callable[[float], float], lo: float, hi: float, tol: float = 0.05,
                   passes: int = 6) -> GoldenResult:
    """Minimise f on [lo, hi] by golden-section search (module docstring, 5.4.1)."""
    if not hi > lo:
        raise ValueError(f"golden_section: need lo < hi, got [{lo}, {hi}]")
    a, b = float(lo), float(hi)
    c = b - INV_PHI * (b - a)
    d = a + INV_PHI * (b - a)
    fc, fd = float(f(c)), float(f(d))
    hist = [(c, fc), (d, fd)]
    k = 0
    while k < passes and (b - a) > tol:
        if fc <= fd:            # minimum in [a, d]
            b, d, fd = d, c, fc
            c = b - INV_PHI * (b - a)
            fc = float(f(c))
            hist.append((c, fc))
        else:                   # minimum in [c, b]
            a, c, fc = c, d, fd
            d = a + INV_PHI * (b - a)
            fd = float(f(d))
            hist.append((d, fd))
        k += 1
    xb, fb = min(hist, key=lambda p: p[1])
    return GoldenResult(xb, fb, a, b, k, len(hist), hist)


def tune_parameters(error: Callable[[dict[str, float]], float], initial: dict[str, float], *,
                    rel_lo: float = 0.5, rel_hi: float = 1.5, tol: float = 0.05, passes: int = 6,
                    sweeps: int = 1) -> tuple[dict[str, float], dict[str, GoldenResult]]:
    """Coordinate-wise golden-section tuning of several parameters, one after another (5.4.1: "the
    optimisation process was carried out in a similar way for the other lateral force parameters").

    error(params) is the weighted error (e.g. steering and suspension RMSE of a model run on training
    laps); each parameter p is searched on [rel_lo p0, rel_hi p0] (sorted, so negative parameters work)
    with the others held at their current values; ``sweeps`` repeats the whole cycle.
    """
    cur = dict(initial)
    results: dict[str, GoldenResult] = {}
    for _ in range(sweeps):
        for name, p0 in initial.items():
            lo, hi = sorted((rel_lo * p0, rel_hi * p0))
            if lo == hi:
                continue

            def f(v, name=name):
                trial = dict(cur)
                trial[name] = v
                return error(trial)

            res = golden_section(f, lo, hi, tol=tol * abs(p0) if tol is not None else 0.0, passes=passes)
            if res.fx <= error(cur):
                cur[name] = res.x
            results[name] = res
    return cur, results
