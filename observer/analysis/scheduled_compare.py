"""The 7.4.2 roll step on the scheduled 800 Hz form and on the non-linear form (issue 5 item 4g).

Non-linear: observer.analysis.roll_step.run (full Kane model, RK4 at 800 Hz). Scheduled:
observer.model.scheduled.ScheduledModel (B = K^-1 Bf, R = K^-1 Gamma tabulated over roll and steer,
Taylor in the suspension and tyre deflections; semi-implicit Euler at 800 Hz, the runtime form of 4.10).
Both get their inputs from the same force law (MF 6.2 tyres with relaxation + force modules,
observer.model.tyre_law.MF62TyreLaw): the tyre slips need the contact kinematics, which the scheduled
tables do not carry (they give pitch and height only), so they come from kane.evaluate_all at the
scheduled state; the tyre lag states advance by their exact exponential step (relax_exact). Same drivers, gains and start state
(steady straight running at 20 m/s from the non-linear model).

Reported: the largest differences over the run in roll, steer, fork extension q1 and front/rear Fy.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from observer.analysis import roll_step
from observer.analysis.ride import Bike, controller_gains, deg, straight_start
from observer.model import kane

DT_S = 1.0 / 800.0
EARLY_S = 1.5           # the turn-in, before the scheduled form's steer oscillation grows (see ARCHITECTURE)


def relax_exact(s, s_ss, ds, dt):
    """Exact step of the slip lags ds/dt = (s_ss - s) r (r = |Vx| / sigma, from the law's rate): as
    observer/tyre/relaxation.py's relax_step, x += (x_ss - x)(1 - exp(-r dt))."""
    out = s.copy()
    gap = s_ss - s
    for i in range(len(s)):
        if abs(gap[i]) > 1e-15:
            r = max(ds[i] / gap[i], 0.0)
            out[i] = s[i] + gap[i] * (1.0 - np.exp(-r * dt))
        else:
            out[i] = s[i] + dt * ds[i]
    return out


def run_scheduled(bike: Bike, t_end_s: float = 3.0, gains=None, sched=None) -> dict:
    from firmware_sim.control import RollController
    from observer.model.scheduled import ScheduledModel

    c = gains or controller_gains()
    m = bike.model
    sched = sched or ScheduledModel(bike.params)
    xr0, drive0 = straight_start(bike, roll_step.SPEED_MPS)
    q, u, s = m.unpack(xr0)
    x = np.empty(22)
    x[0::2], x[1::2] = u, q
    s = np.array(s, float)
    a, b = np.radians(roll_step.ROLL_FROM_DEG), np.radians(roll_step.ROLL_TO_DEG)
    ctrl = RollController(c, float(q[8]))
    kp, ki = c["speed_kp_nm_per_mps"], c["speed_ki_nm_per_m"]
    period = 1.0 / c["update_rate_hz"]
    extra = np.zeros(21)
    integ, t_upd, tsteer = 0.0, None, 0.0
    ws = kane.Workspace()
    rows = []
    n = int(round(t_end_s / DT_S))
    for k in range(n + 1):
        t = k * DT_S
        q, u = x[1::2].copy(), x[0::2].copy()
        v_long = u[6] * np.cos(q[9]) + u[7] * np.sin(q[9])
        if t_upd is None or t - t_upd >= period - 1e-12:
            h = 0.0 if t_upd is None else t - t_upd
            t_upd = t
            tsteer = ctrl.step(b if t >= roll_step.STEP_TIME_S else a, float(q[8]), float(u[8]), h)
            err = roll_step.SPEED_MPS - v_long
            integ += err * h
            extra[17] = drive0 + kp * err + ki * integ
            extra[19] = tsteer
        kin = kane.evaluate_all(q, u, bike.params, ws).kin
        u_in, ds = m.law.inputs_and_rates(q, u, kin, s)
        rows.append((t, q[8], q[10], q[0], u_in[1], u_in[4], tsteer))
        if k < n:
            x = sched.step(x, u_in + extra, DT_S)
            s = relax_exact(s, m.law.steady_states(q, u, kin), ds, DT_S)
            if not np.all(np.isfinite(x)):
                raise FloatingPointError(f"{bike.path}: scheduled roll step diverged at t = {t:.3f} s")
    arr = np.array(rows)
    names = ("t_s", "roll_rad", "steer_rad", "fork_m", "fy_front_n", "fy_rear_n", "steer_torque_nm")
    return {nm: arr[:, i] for i, nm in enumerate(names)}


def differences(nl: dict, sc: dict, t_max_s: float | None = None) -> dict:
    keep = np.ones(len(nl["t_s"]), bool) if t_max_s is None else nl["t_s"] <= t_max_s
    nl = {k: v[keep] for k, v in nl.items() if isinstance(v, np.ndarray) and v.ndim == 1 and len(v) == len(keep)}
    t = nl["t_s"]
    f = lambda key: np.interp(t, sc["t_s"], sc[key]) - nl[key]
    droll, dsteer, dfork = deg(f("roll_rad")), deg(f("steer_rad")), 1e3 * f("fork_m")
    dfyf, dfyr = f("fy_front_n"), f("fy_rear_n")
    worst = lambda d: {"max_abs": float(np.max(np.abs(d))), "at_s": float(t[np.argmax(np.abs(d))])}
    return {"roll_deg": worst(droll), "steer_deg": worst(dsteer), "fork_mm": worst(dfork),
            "fy_front_n": worst(dfyf), "fy_rear_n": worst(dfyr),
            "steer_torque_nm": worst(f("steer_torque_nm")),
            "rms": {"roll_deg": float(np.sqrt(np.mean(droll ** 2))), "steer_deg": float(np.sqrt(np.mean(dsteer ** 2))),
                    "fork_mm": float(np.sqrt(np.mean(dfork ** 2))), "fy_front_n": float(np.sqrt(np.mean(dfyf ** 2)))},
            "scale": {"roll_deg": float(np.max(np.abs(deg(nl["roll_rad"])))),
                      "steer_deg": float(np.max(np.abs(deg(nl["steer_rad"])))),
                      "fy_front_n": float(np.max(np.abs(nl["fy_front_n"])))}}


def register(sub) -> None:
    p = sub.add_parser("rollstep-scheduled", help="the 7.4.2 roll step on the scheduled vs the non-linear form")
    p.add_argument("--bike", default=None, help="bike YAML (default configs/bikes/cbr600rr.yaml)")
    p.add_argument("--duration", type=float, default=3.0)
    p.add_argument("--json", metavar="OUT.json")
    p.add_argument("--plot", metavar="OUT.png")
    p.set_defaults(func=_cmd)


def _cmd(args) -> int:
    bike = Bike.load(args.bike)
    _, nl = roll_step.run(bike, args.duration)
    sc = run_scheduled(bike, args.duration)
    res = {"bike": bike.path, "duration_s": args.duration, "differences": differences(nl, sc),
           f"differences_to_{EARLY_S:g}s": differences(nl, sc, EARLY_S),
           "nonlinear": roll_step.metrics(nl)}
    print(json.dumps(res, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2))
    if args.plot:
        roll_step.plot(nl, args.plot, title="Roll step 0 -> 50 deg at 20 m/s: non-linear (solid) vs scheduled "
                       "(dashed)", extra=sc | {"label": "scheduled"})
    return 0
