"""`motobs bench` metrics of the force stage: one full u_in assembly (800 Hz path)."""
from __future__ import annotations

import numpy as np
from numba import njit

from observer.bench import time_call
from observer.config import config_path
from observer.forces.assemble import N_DIAG, BikeForces, assemble_u_in, frame_angular_velocity_approx
from observer.model.layout import N_INPUT


@njit(cache=True)
def _loop(n, q, u, drv, tyre, w, out, diag, f_spring, f_dv, f_df, r_q2, r_dl, r_st, r_dv, r_dt, chain_p,
          aero_p, e_wrpm, e_wtq, e_crpm, e_ctq, e_th, e_fr, misc):
    acc = 0.0
    for k in range(n):
        q[1] = 0.12 + 1e-6 * (k % 7)          # keep the work from being hoisted out of the loop
        assemble_u_in(q, u, drv, tyre, w, out, diag, f_spring, f_dv, f_df, r_q2, r_dl, r_st, r_dv, r_dt,
                      chain_p, aero_p, e_wrpm, e_wtq, e_crpm, e_ctq, e_th, e_fr, misc)
        acc += out[12]
    return acc


def run_bench() -> dict[str, float]:
    bike = BikeForces.from_file(config_path("bikes", "cbr600rr.yaml"))
    q = np.zeros(11)
    u = np.zeros(11)
    q[0], q[1], q[8] = 0.08, 0.12, 0.5
    u[4], u[5], u[6], u[9] = 100.0, 95.0, 30.0, -0.3
    drv = bike.driver(throttle=0.6, gear=3, brake_front_bar=2.0)
    tyre = np.zeros(10)
    w = frame_angular_velocity_approx(q, u)
    out = np.zeros(N_INPUT)
    diag = np.zeros(N_DIAG)
    packed = bike.packed()

    def call():
        assemble_u_in(q, u, drv, tyre, w, out, diag, *packed)

    n = 1000

    def batch():
        for _ in range(n):
            call()

    def jit_batch():
        _loop(n, q, u, drv, tyre, w, out, diag, *packed)

    # inside a jitted loop (how the 800 Hz step calls it) and from Python (dispatch of 24 arguments)
    return {"forces_u_in_us": time_call(jit_batch, min_time_s=0.3) / n * 1e6,
            "forces_u_in_python_call_us": time_call(batch, min_time_s=0.3) / n * 1e6}
