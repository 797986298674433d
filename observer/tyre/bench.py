"""Tyre benchmarks for ``motobs bench``: microseconds per MF 6.2 evaluation.

tyre_eval_us              scalar njit path, front + rear tyre in one call (the 800 Hz loop's use)
tyre_eval_vec_us_per_point vectorised numpy path, per point, 10 000 points in one call
"""
from __future__ import annotations

import numpy as np
from numba import njit

from observer.bench import time_call
from observer.config import config_path
from observer.tyre.mf62 import mf62_steady
from observer.tyre.mf62_scalar import tyre_scalar
from observer.tyre.params import load_tir


@njit(cache=False)   # calls tyre_scalar of another file: see relaxation.transient_tyre_step
def _both_tyres(pf, pr, fz_f, fz_r, kappa_f, kappa_r, alpha_f, alpha_r, gamma, vx):
    f = tyre_scalar(pf, fz_f, kappa_f, alpha_f, gamma, vx, 0.0)
    r = tyre_scalar(pr, fz_r, kappa_r, alpha_r, gamma, vx, 0.0)
    return f[0] + r[0], f[1] + r[1]


def run_bench() -> dict[str, float]:
    front = load_tir(config_path("tyres", "dunlop_d211_front_tuned.tir"))
    rear = load_tir(config_path("tyres", "dunlop_d211_rear_tuned.tir"))
    pf, pr = front.to_vector(), rear.to_vector()
    scalar_s = time_call(lambda: _both_tyres(pf, pr, 1200.0, 1500.0, -0.02, 0.05, 0.01, 0.02, 0.7, 30.0))
    n = 10_000
    rng = np.random.default_rng(0)
    fz = rng.uniform(200, 3000, n)
    kappa = rng.uniform(-0.3, 0.3, n)
    alpha = rng.uniform(-0.2, 0.2, n)
    gamma = rng.uniform(-1.0, 1.0, n)
    vec_s = time_call(lambda: mf62_steady(front, fz, kappa, alpha, gamma, 30.0), min_time_s=0.5, warmup=1)
    return {"tyre_eval_us": scalar_s * 1e6, "tyre_eval_vec_us_per_point": vec_s * 1e6 / n}
