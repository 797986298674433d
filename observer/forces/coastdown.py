"""Freewheel coast-down on the full non-linear model (issue 5 item 4a; thesis 4.5.5, 6.7, 7.2).

The bike runs straight at v0 in steady state (observer.model.linearise.steady_state, drive torque
found by root-finding), the drive is released with the clutch out, and the full Kane model
(observer.model.kane) with these force modules and the linear slip-stiffness tyre law
(observer.model.linear_tyre; slopes of the D211 .tir, straight running only needs the longitudinal
slip stiffness) is integrated by classical RK4 at a fixed step. The thesis's fit (eq. 4.2)

    a = p v^2 + q v + r

is then made to the simulated road speed: least squares of dv/dt (central differences of the speed
record, as a speed logger would give it) against v. With CdA, Fr and the wheel-inertia drag share of
observer/forces/aero.py the fit must come back to the thesis's p, q, r.

Wheel slip: kappa = (u R_loaded - v) / v per wheel (u relative to the carrier, layout.py). With Fr
applied as wheel torques (4.5.5) the tyres must push the wheels back against those torques, so the
freewheel tyre forces are Fx = share x Fr minus the (small) wheel-inertia part; the thesis's "shear
forces in the positive X direction" of Fig. 4.11 are the inertia part alone.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from observer.forces.assemble import BikeForces
from observer.model import kane
from observer.model.kane import KIN
from observer.model.linear_tyre import LinearTyreLaw
from observer.model.linearise import ReducedModel, steady_state
from observer.model.params import load_bike

THESIS_PQR = (-932.95e-6, -2.91e-3, -189.67e-3)     # eq. 4.2


@dataclass
class CoastDown:
    t_s: np.ndarray
    speed_mps: np.ndarray
    accel_mps2: np.ndarray
    slip_front: np.ndarray
    slip_rear: np.ndarray
    fork_m: np.ndarray
    swingarm_rad: np.ndarray
    fx_front_n: np.ndarray           # tyre longitudinal forces (contact frame, + forward)
    fx_rear_n: np.ndarray
    pqr: tuple[float, float, float]

    def to_json(self) -> dict:
        p, q, r = self.pqr
        tp, tq, tr = THESIS_PQR
        return {"fit": {"p_per_m": p, "q_per_s": q, "r_mps2": r},
                "thesis": {"p_per_m": tp, "q_per_s": tq, "r_mps2": tr},
                "ratio_to_thesis": {"p": p / tp, "q": q / tq, "r": r / tr},
                "duration_s": float(self.t_s[-1]), "v_start_mps": float(self.speed_mps[0]),
                "v_end_mps": float(self.speed_mps[-1]),
                "mean_slip_front": float(np.mean(self.slip_front[self.t_s > 0.5])),
                "mean_slip_rear": float(np.mean(self.slip_rear[self.t_s > 0.5]))}

    def plot(self, path: str | Path) -> Path:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=False)
        ax[0].plot(self.t_s, self.speed_mps, label="simulated (full model)")
        ax[0].set_xlabel("time [s]"), ax[0].set_ylabel("road speed [m/s]"), ax[0].grid(True)
        ax[0].set_title("Freewheel coast-down (thesis Figs. 4.13, 6.27, 7.1)")
        v = np.linspace(self.speed_mps.min(), self.speed_mps.max(), 100)
        keep = self.t_s > 0.5
        ax[1].plot(self.speed_mps[keep], self.accel_mps2[keep], ".", ms=1, label="simulated dv/dt")
        ax[1].plot(v, np.polyval(self.pqr, v), label="fit a = p v^2 + q v + r")
        ax[1].plot(v, np.polyval(THESIS_PQR, v), "--", label="thesis eq. 4.2")
        ax[1].set_xlabel("road speed [m/s]"), ax[1].set_ylabel("acceleration [m/s^2]"), ax[1].grid(True)
        ax[1].legend()
        ax[2].plot(self.t_s, 1e3 * self.fork_m, label="q1 fork extension [mm]")
        ax[2].plot(self.t_s, 1e3 * self.swingarm_rad, label="q2 swing-arm [mrad]")
        ax[2].set_xlabel("time [s]"), ax[2].grid(True), ax[2].legend()
        fig.tight_layout()
        path = Path(path)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path


def fit_pqr(v: np.ndarray, a: np.ndarray) -> tuple[float, float, float]:
    """Least-squares a = p v^2 + q v + r (eq. 4.2)."""
    A = np.column_stack([v * v, v, np.ones_like(v)])
    sol, *_ = np.linalg.lstsq(A, a, rcond=None)
    return float(sol[0]), float(sol[1]), float(sol[2])


def simulate_freewheel(bike_path: str | Path, v0_mps: float = 60.0, v_end_mps: float = 15.0,
                       dt_s: float = 1.0 / 400.0, t_max_s: float = 60.0) -> CoastDown:
    bp = load_bike(bike_path)
    forces = BikeForces.from_file(bike_path)
    free = forces.driver(gear=0, clutch=0.0)
    i_w = (KIN["omega_A_x"], KIN["omega_A_y"], KIN["omega_A_z"])

    def extra(q, u, kin):
        return forces.u_in(q, u, free, omega_A=np.array([kin[i_w[0]], kin[i_w[1]], kin[i_w[2]]]))[0]

    law = LinearTyreLaw(bp, extra=extra)
    model = ReducedModel(bp, law)
    xr, _, info = steady_state(model, v0_mps)
    iv = model.n_pos + model.spd.index(7)
    i5 = model.n_pos + model.spd.index(5)
    i6 = model.n_pos + model.spd.index(6)
    f = model.rhs
    ts, vs, sf, sr, q1s, q2s, fxf, fxr = [], [], [], [], [], [], [], []
    n_pos_spd = model.n_pos + model.n_spd
    t = 0.0
    ws = kane.Workspace()
    while t <= t_max_s:
        q, u, _ = model.unpack(xr)
        kin = kane.evaluate_all(q, u, bp, ws).kin
        v = xr[iv]
        ts.append(t)
        vs.append(v)
        sf.append((xr[i5] * kin[KIN["loaded_radius_front_m"]] - v) / v)
        sr.append((xr[i6] * kin[KIN["loaded_radius_rear_m"]] - v) / v)
        q1s.append(q[0])
        q2s.append(q[1])
        ui, _ = law.inputs_and_rates(q, u, kin, xr[n_pos_spd:])
        fxf.append(ui[0])
        fxr.append(ui[3])
        if v <= v_end_mps:
            break
        k1 = f(xr)
        k2 = f(xr + 0.5 * dt_s * k1)
        k3 = f(xr + 0.5 * dt_s * k2)
        k4 = f(xr + dt_s * k3)
        xr = xr + dt_s / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt_s
    t_arr, v_arr = np.array(ts), np.array(vs)
    a_arr = np.gradient(v_arr, t_arr)
    keep = t_arr > 0.5          # skip the release transient (suspension settling after the drive is cut)
    return CoastDown(t_arr, v_arr, a_arr, np.array(sf), np.array(sr), np.array(q1s), np.array(q2s),
                     np.array(fxf), np.array(fxr), fit_pqr(v_arr[keep][1:-1], a_arr[keep][1:-1]))


def register(sub) -> None:
    """`motobs analyze freewheel`: the freewheel coast-down of issue 5 item 4a."""
    p = sub.add_parser("freewheel", help="freewheel coast-down on the full model; fit a = p v^2 + q v + r")
    p.add_argument("--bike", default=None, help="bike YAML (default configs/bikes/cbr600rr.yaml)")
    p.add_argument("--v0", type=float, default=60.0, help="start speed, m/s")
    p.add_argument("--v-end", type=float, default=20.0, help="end speed, m/s")
    p.add_argument("--rate-hz", type=float, default=400.0, help="fixed RK4 rate")
    p.add_argument("--json", metavar="OUT.json", help="fit p, q, r beside the thesis's eq. 4.2, slips, duration")
    p.add_argument("--plot", metavar="OUT.png", help="speed, deceleration vs the fit, suspension (Figs. 4.13, 7.1)")
    p.set_defaults(func=_cmd)


def _cmd(args) -> int:
    import json

    from observer.config import config_path
    bike = args.bike or config_path("bikes", "cbr600rr.yaml")
    cd = simulate_freewheel(bike, args.v0, args.v_end, dt_s=1.0 / args.rate_hz)
    res = cd.to_json()
    print(json.dumps(res, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2))
    if args.plot:
        cd.plot(args.plot)
    return 0
