"""The thesis's own linearisation for the root locus (7.8, eq. 7.4): tyre forces as linear functions of
roll angle only.

The thesis did not differentiate its tyre model: it ran the model on training data (roll changed in
steps, Fig. 7.16), regressed each tyre-force input on the state and kept only the roll angle q9
("This gave good steady state accuracy although the transient response is not predicted well"), so that
u = Kin x + u' with the tyre rows of Kin non-zero in the q9 column only; the suspension (and tyre
vertical) forces entered as spring and damping constants. The poles are eig(A + B Kin).

ThesisKinLaw reproduces that force law about an operating point (speed v, roll phi0): every tyre force
and moment except Fz (Fx, Fy, Mx, Mz of both wheels) is F(phi0) + dF/dphi (q9 - phi0), with F(phi) the
steady-turn values of the full MF 6.2 law at speed v (observer.analysis.steady_turn; dF/dphi by central
differences over +-ROLL_STEP_DEG - the noise-free limit of the thesis's regression); Fz and the force
modules (suspension, drag, damper) are as in MF62TyreLaw. No slip states: the regressed forces have none.
Comparing its modes with the exact Jacobian (observer.model.linearise.modes with MF62TyreLaw) separates
what the thesis's figures owe to the bike from what they owe to this linearisation.
"""
from __future__ import annotations

import math

import numpy as np

from observer.analysis.steady_turn import SteadyTurnSolver
from observer.model import kane
from observer.model.linearise import ReducedModel
from observer.model.tyre_law import MF62TyreLaw

ROLL_STEP_DEG = 2.0
REGRESSED = (0, 1, 3, 4, 13, 15, 16, 18)     # u_in: Ffwx Ffwy Frwx Frwy Tfwx Tfwz Trwx Trwz (Table 4.9)


def steady_tyre_inputs(model: ReducedModel, turn) -> np.ndarray:
    q, u, s = model.unpack(turn.xr)
    ws = kane.evaluate_all(q, u, model.params, model.ws)
    u_in, _ = model.law.inputs_and_rates(q, u, ws.kin, s)
    return u_in[list(REGRESSED)]


class ThesisKinLaw:
    """Tyre forces linear in roll only, about (speed, roll0) (module docstring)."""

    n_states = 0

    def __init__(self, params, speed_mps: float, roll0_rad: float, inner: MF62TyreLaw | None = None):
        self.inner = inner or MF62TyreLaw(params)
        self.params = params
        solver = SteadyTurnSolver(ReducedModel(params, self.inner))
        h = math.radians(ROLL_STEP_DEG)
        rolls = [roll0_rad - h, roll0_rad, roll0_rad + h]
        turns = {}
        for r in rolls:
            turns[r] = (solver.sweep([speed_mps], r)[0] if abs(r) > 1e-9 else solver.solve(speed_mps, 0.0))
        f = {r: steady_tyre_inputs(solver.model, t) for r, t in turns.items()}
        self.roll0 = roll0_rad
        self.f0 = f[rolls[1]]
        self.slope = (f[rolls[2]] - f[rolls[0]]) / (2 * h)

    def vertical_stiffness(self, wheel: int) -> float:
        return self.inner.vertical_stiffness(wheel)

    def steady_states(self, q, u, kin):
        return np.zeros(0)

    def inputs_and_rates(self, q, u, kin, s):
        u_in, _ = self.inner.inputs_and_rates(q, u, kin, self.inner.steady_states(q, u, kin))
        u_in = u_in.copy()
        u_in[list(REGRESSED)] = self.f0 + self.slope * (q[8] - self.roll0)
        return u_in, np.zeros(0)


def thesis_modes(params, speed_mps: float, roll_rad: float = 0.0) -> dict:
    from observer.model.linearise import modes
    return modes(params, ThesisKinLaw(params, speed_mps, roll_rad), speed_mps, roll_rad)
