"""Steady turns at constant roll over a speed range (issue 5 item 4c; thesis 7.4.1, Fig. 7.10).

A steady turn at ground speed v and roll phi is the root of du/dt = 0 of the full non-linear model
(observer.model.kane + MF 6.2 tyres + force modules, observer.model.tyre_law.MF62TyreLaw) in the
heading-frame reduced state of observer.model.linearise.ReducedModel. Unknowns (as
linearise.steady_state): suspension and tyre deflections q1..q4, steer q11, wheel spins u5, u6,
lateral ground speed v_lat, yaw rate u10, drive torque Trwy and steering torque Tsteer.

linearise.steady_state starts every solve from the kinematic guess (yaw rate -g tan(phi)/v), which does
not converge at low speed in a 45 deg turn (turn radius ~3 m at 5 m/s). Here the same equations are
solved by continuation: the previous speed's solution is the next speed's start, the sweep running out
from a speed where the kinematic guess converges (20 m/s).

Signs (ISO, ARCHITECTURE.md): roll > 0 is a right-hand turn, yaw rate < 0; steering torque > 0 steers
left, i.e. AGAINST a right-hand turn (the thesis's "opposite direction to the turn" at low speed);
negative torque steers into it. The thesis plots the same signs (right-hand turn, torque to the left at
low speed positive; after the zero crossing negative: the self-stabilising region, 7.4.1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from observer.model import kane
from observer.model.linearise import STEADY_TOL, ReducedModel, SteadyStateError

SEED_SPEED_MPS = 20.0


@dataclass
class SteadyTurn:
    """One steady turn: the reduced state, the extra inputs (drive, steering torque) and named values."""
    speed_mps: float
    roll_rad: float
    xr: np.ndarray
    extra_in: np.ndarray
    unknowns: np.ndarray = field(repr=False)
    steer_torque_nm: float = 0.0
    drive_torque_nm: float = 0.0
    steer_rad: float = 0.0
    yaw_rate_radps: float = 0.0
    residual: float = 0.0

    def to_json(self) -> dict:
        return {"speed_mps": float(self.speed_mps), "roll_deg": math.degrees(self.roll_rad),
                "steer_torque_nm": self.steer_torque_nm, "drive_torque_nm": self.drive_torque_nm,
                "steer_deg": math.degrees(self.steer_rad), "yaw_rate_radps": self.yaw_rate_radps,
                "residual": self.residual}


class SteadyTurnSolver:
    """Root finder for steady turns with an explicit start (the unknowns of the module docstring)."""

    def __init__(self, model: ReducedModel):
        self.model = model
        bp = model.params
        self.q_ref = bp.q_reference()
        self.free_pos = [r for r in model.pos if r != 9]
        self.eq_idx = [model.n_pos + i for i, r in enumerate(model.spd)
                       if r in (*self.free_pos, 5, 6, 7, 8, 9, 10, 11)]
        self.wb = float(np.linalg.norm(bp.points_ref["G"] - bp.points_ref["D"]))

    def build(self, x, speed, roll):
        q = self.q_ref.copy()
        u = np.zeros(11)
        q[8] = roll
        for i, r in enumerate(self.free_pos):
            q[r - 1] = x[i]
        k = len(self.free_pos)
        u[4], u[5], u[7], u[9] = x[k], x[k + 1], x[k + 2], x[k + 3]
        u[6] = speed
        return q, u, x[k + 4], x[k + 5]

    def pack(self, q, u):
        m = self.model
        xr = np.zeros(m.nx)
        for i, r in enumerate(m.pos):
            xr[i] = q[r - 1]
        for i, r in enumerate(m.spd):
            xr[m.n_pos + i] = u[r - 1]
        if m.n_tyre:
            ws = kane.evaluate_all(q, u, m.params, m.ws)
            xr[m.n_pos + m.n_spd:] = m.law.steady_states(q, u, ws.kin)
        return xr

    @staticmethod
    def extra(trwy, tsteer):
        e = np.zeros(21)
        e[17], e[19] = trwy, tsteer
        return e

    def kinematic_guess(self, speed, roll):
        bp = self.model.params
        g = bp.gravity_mps2
        yaw0 = -g * math.tan(roll) / speed
        x0 = [self.q_ref[r - 1] for r in self.free_pos]
        if 11 in self.free_pos:
            x0[self.free_pos.index(11)] = self.wb * yaw0 / speed / math.cos(roll)
        for i, r in enumerate(self.free_pos):
            if r in (3, 4):
                x0[i] = 0.5 * bp.total_mass_kg * g / self.model.law.vertical_stiffness(r - 3)
        return np.array(x0 + [speed / bp.front.radius_m, speed / bp.rear.radius_m, 0.0, yaw0, 0.0, 0.0])

    def solve(self, speed, roll, x0=None) -> SteadyTurn:
        x0 = self.kinematic_guess(speed, roll) if x0 is None else np.asarray(x0, float)

        def residual(x):
            q, u, trwy, tst = self.build(x, speed, roll)
            return self.model.rhs(self.pack(q, u), self.extra(trwy, tst))[self.eq_idx]

        sol = optimize.least_squares(residual, x0, method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14,
                                     x_scale="jac", max_nfev=600)
        res = float(np.max(np.abs(sol.fun)))
        g = self.model.params.gravity_mps2
        if not np.isfinite(res) or res > STEADY_TOL * max(1.0, g):
            raise SteadyStateError(f"{self.model.params.file}: no steady turn at {speed:g} m/s, roll "
                                   f"{math.degrees(roll):g} deg (largest residual du/dt {res:.3g})")
        q, u, trwy, tst = self.build(sol.x, speed, roll)
        return SteadyTurn(speed, roll, self.pack(q, u), self.extra(trwy, tst), sol.x.copy(),
                          float(tst), float(trwy), float(q[10]), float(u[9]), res)

    def sweep(self, speeds, roll, seed_speed=SEED_SPEED_MPS, max_step_mps=2.5) -> list[SteadyTurn]:
        """Steady turns at every speed (any order), by continuation out from seed_speed in steps of at
        most max_step_mps (intermediate solves are not returned)."""
        speeds = sorted(float(v) for v in speeds)
        seed = self.solve(seed_speed, roll)
        out = {}
        for branch in ([v for v in speeds if v >= seed_speed], [v for v in reversed(speeds) if v < seed_speed]):
            cur = seed
            for v in branch:
                n = max(1, int(math.ceil(abs(v - cur.speed_mps) / max_step_mps)))
                for vv in np.linspace(cur.speed_mps, v, n + 1)[1:]:
                    x0 = cur.unknowns.copy()
                    k = len(self.free_pos)
                    x0[k] *= vv / cur.speed_mps                   # spins scale with speed
                    x0[k + 1] *= vv / cur.speed_mps
                    x0[k + 3] *= cur.speed_mps / vv               # yaw rate ~ 1/v at constant a_y
                    cur = self.solve(vv, roll, x0)
                out[v] = cur
        return [out[v] for v in speeds]


THESIS_FIG_7_10 = "steering torque against the turn at low speed, zero crossing, then into the turn to 60 m/s"


def crossing_speed(speeds, torques) -> float | None:
    """First speed where the steady steering torque changes sign (linear interpolation), or None."""
    v, tq = np.asarray(speeds, float), np.asarray(torques, float)
    for k in range(len(v) - 1):
        if tq[k] == 0.0:
            return float(v[k])
        if tq[k] * tq[k + 1] < 0:
            return float(v[k] - tq[k] * (v[k + 1] - v[k]) / (tq[k + 1] - tq[k]))
    return None


def analyse(bike_path=None, speeds=None, roll_deg: float = 45.0) -> dict:
    from observer.analysis.ride import Bike
    bike = Bike.load(bike_path)
    speeds = speeds or [5.0, 7.5, 10.0, 12.5, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0]
    turns = SteadyTurnSolver(bike.model).sweep(speeds, math.radians(roll_deg))
    rows = [t.to_json() for t in turns]
    tq = [r["steer_torque_nm"] for r in rows]
    return {"bike": bike.path, "roll_deg": roll_deg, "turns": rows,
            "steer_torque_crossing_speed_mps": crossing_speed(speeds, tq),
            "low_speed_torque_sign": float(np.sign(tq[0])), "high_speed_torque_sign": float(np.sign(tq[-1])),
            "thesis": THESIS_FIG_7_10}


def plot(res: dict, path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = [r["speed_mps"] for r in res["turns"]]
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    ax[0].plot(v, [r["yaw_rate_radps"] for r in res["turns"]], "o-")
    ax[0].set_ylabel("yaw rate [rad/s]")
    ax[1].plot(v, [r["steer_torque_nm"] for r in res["turns"]], "o-")
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set_ylabel("steering torque [N m]\n(+ = to the left, against the turn)")
    ax[2].plot(v, [r["steer_deg"] for r in res["turns"]], "o-")
    ax[2].set_ylabel("steer angle [deg]")
    ax[2].set_xlabel("road speed [m/s]")
    for a in ax:
        a.grid(True)
    ax[0].set_title(f"Steady right-hand turn at {res['roll_deg']:g} deg roll (thesis Fig. 7.10)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def register(sub) -> None:
    p = sub.add_parser("steady-turn", help="steady turns at constant roll vs speed (7.4.1, Fig. 7.10)")
    p.add_argument("--bike", default=None, help="bike YAML (default configs/bikes/cbr600rr.yaml)")
    p.add_argument("--roll-deg", type=float, default=45.0)
    p.add_argument("--speeds", default=None, help="comma-separated m/s (default 5 ... 60)")
    p.add_argument("--json", metavar="OUT.json")
    p.add_argument("--plot", metavar="OUT.png")
    p.set_defaults(func=_cmd)


def _cmd(args) -> int:
    import json
    speeds = [float(s) for s in args.speeds.split(",")] if args.speeds else None
    res = analyse(args.bike, speeds, args.roll_deg)
    print(json.dumps(res, indent=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
    if args.plot:
        plot(res, args.plot)
    return 0
