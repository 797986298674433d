"""`motobs bench` metrics of the observer components: wheel-speed KF (numba core, numba through the
Python wrapper, filterpy reference), TC+ABS, steering correction, rider-CoM estimate.

The numba-core numbers are what the assembled 800 Hz step pays when it calls the @njit functions
from its own @njit code; the wrapper numbers include one Python call and the result dataclass.
"""
from __future__ import annotations

import numpy as np

from numba import njit

from observer.bench import time_call
from observer.control.crash_avoidance import CrashAvoidance
from observer.control.abs import abs_step
from observer.control.slip import slip_ratio
from observer.control.tc import tc_torque_reduction
from observer.estimator.gyro_correction import SteeringCorrection, steering_correction_step
from observer.estimator.rider_com import (
    RiderComEstimator, RiderComParams, rider_offset_scalar, surrogate_accelerations, usability_step)
from observer.estimator.wheel_speed_kf import (
    N_OUT, FilterpyWheelSpeedKF, WheelSpeedKF, WheelSpeedKFParams, run_wheel_kf, wheel_kf_step)


@njit(cache=True)
def _chained(n, p_kf, x, P, rej, last, out, roll_tab, tgt_tab, ktc, abs_disable, sc_state, sc_gains,
             use_state, use_p, w_f, w_r, a_model):
    """All component cores of one observer step, n times (what the assembled step pays for them)."""
    acc = 0.0
    active_f = False
    active_r = False
    for k in range(n):
        wheel_kf_step(x, P, rej, last, p_kf, a_model[k], w_f[k], w_r[k], 0.3, 0.312, 1.0, 1.0, 0.0,
                      0.0, out)
        v = x[0]
        kf_ = slip_ratio(w_f[k], 0.3, v, 3.0)
        kr_ = slip_ratio(w_r[k], 0.312, v, 3.0)
        red = tc_torque_reduction(kr_, 0.6, roll_tab, tgt_tab, ktc)
        ff, active_f = abs_step(kf_, 0.08, active_f, -0.05, -0.03, 2.0, 0.0, abs_disable)
        fr, active_r = abs_step(kr_, -1.0, active_r, -0.05, -0.03, 2.0, 0.0, np.inf)
        t = steering_correction_step(sc_state, sc_gains, 0.01, 0.02, 0.03, 0.6, 0.01)
        ays, azs = surrogate_accelerations(0.6, v, -0.4, 1.9, 9.81)
        usability_step(use_state, use_p, -1.0, 12.0, ays, azs)
        off = rider_offset_scalar(ays, azs, -0.07, 0.55, 1.35)
        acc += red + ff + fr + t + off
    return acc


def run_bench() -> dict[str, float]:
    params = WheelSpeedKFParams.load()
    n = 8000
    rng = np.random.default_rng(0)
    a = rng.normal(0, 2, n)
    z = 30 + rng.normal(0, 0.1, n)
    one, zero = np.ones(n), np.zeros(n)
    p, x0, P0 = params.packed(), np.array([30.0, 0.0]), params.initial_covariance()
    w = z / 0.3
    r = np.full(n, 0.3)
    run_wheel_kf(p, x0, P0, a, w, w, r, r, one, one, zero, zero)          # compile
    batch_s = time_call(lambda: run_wheel_kf(p, x0, P0, a, w, w, r, r, one, one, zero, zero),
                        min_time_s=0.3)

    x, P, rej, out = x0.copy(), P0.copy(), np.zeros(2, np.int64), np.zeros(N_OUT)
    last = np.full(2, np.nan)
    core_s = time_call(lambda: wheel_kf_step(x, P, rej, last, p, 0.5, 100.0, 96.0, 0.3, 0.312, 1.0,
                                             1.0, 0.0, 0.01, out), min_time_s=0.3)
    nb = WheelSpeedKF(params, 30.0)
    wrap_s = time_call(lambda: nb.step(0.5, 100.0, 96.0, 0.3, 0.312), min_time_s=0.3)
    fp = FilterpyWheelSpeedKF(params, 30.0)
    fp_s = time_call(lambda: fp.step(0.5, 100.0, 96.0, 0.3, 0.312), min_time_s=0.3)

    ca = CrashAvoidance.from_config()
    ca_s = time_call(lambda: ca.step(100.0, 98.0, 0.3, 0.312, 30.0, 30.0, 0.6, 0.08), min_time_s=0.3)
    tc = ca.tc
    af = ca.abs_front
    core_tcabs_s = time_call(lambda: (
        tc_torque_reduction(0.1, 0.6, tc.roll_table_rad, tc.slip_target_table, tc.ktc_nm),
        abs_step(-0.06, 0.08, False, -0.05, -0.03, 2.0, 0.0, af.disable_extension_m),
        abs_step(-0.06, -1.0, False, -0.05, -0.03, 2.0, 0.0, np.inf)), min_time_s=0.3)

    sc = SteeringCorrection.load()
    st, g = sc.state, sc.gains
    sc_core_s = time_call(lambda: steering_correction_step(st, g, 0.01, 0.02, 0.03, 0.5, 0.01), min_time_s=0.3)

    rc = RiderComEstimator(RiderComParams.load(), 270.0, 200.0, params.dt_s)
    rc_s = time_call(lambda: rc.step(-1.5, 13.9, 0.8, 30.0, -0.45, -0.07, 0.55), min_time_s=0.3)

    w_f = (30 + rng.normal(0, 0.1, n)) / 0.3
    w_r = (30 + rng.normal(0, 0.1, n)) / 0.312
    xc, Pc, rejc, lastc, outc = x0.copy(), P0.copy(), np.zeros(2, np.int64), np.full(2, np.nan), np.zeros(N_OUT)
    st2, use_state = np.zeros(2), np.zeros(len(rc.usability.s))
    args = (n, p, xc, Pc, rejc, lastc, outc, tc.roll_table_rad, tc.slip_target_table, tc.ktc_nm,
            af.disable_extension_m, st2, g, use_state, rc.usability.p, w_f, w_r, a)
    _chained(*args)
    chained_s = time_call(lambda: _chained(*args), min_time_s=0.3)

    return {
        "observer_components_step_us": chained_s / n * 1e6,
        "wheel_kf_numba_step_us": core_s * 1e6,
        "wheel_kf_numba_batch_us_per_step": batch_s / n * 1e6,
        "wheel_kf_numba_wrapper_step_us": wrap_s * 1e6,
        "wheel_kf_filterpy_step_us": fp_s * 1e6,
        "tc_abs_core_step_us": core_tcabs_s * 1e6,
        "tc_abs_wrapper_step_us": ca_s * 1e6,
        "steering_correction_core_step_us": sc_core_s * 1e6,
        "rider_com_wrapper_step_us": rc_s * 1e6,
    }
