"""First-order tyre transients (5.2.16): slip states lagged with relaxation lengths sigma_x, sigma_y.

The thesis derives the lag of Fx and Fy from carcass compliance (eqs. 5.6-5.16): a first-order
system with distance constant sigma (time constant sigma/|Vx|),

    sigma_x = Kxk / Cx   (5.12),    sigma_y = Kya / Cy   (5.16),
    Cx = Cx0 (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi),  Cy likewise with PCFY1-3 (A.6).

Here the lag acts on the slips, as in MF-Swift's linear transient model (in the linear range this is
the thesis's force lag, and near saturation it keeps the force on the Magic Formula curve):

    d(kappa')/dt = (kappa - kappa') |Vx| / sigma_x,    d(alpha')/dt = (alpha - alpha') |Vx| / sigma_y

stepped with the exact discretisation for a steady slip over the step,

    x[k+1] = x_ss + (x[k] - x_ss) exp(-|Vx| dt / sigma),

stable at any dt. Vx = 0 freezes the state (no rolling, no relaxation); sigma -> 0 (Fz -> 0, the
wheel in the air) makes the slip follow its steady value at once. Nothing divides by zero.

Scalar njit (800 Hz loop): ``relax_step``; ``transient_tyre_step(pvec, state, ...)`` evaluates the
tyre at the lagged slips held in ``state = [kappa', alpha']`` and advances the state.
Vectorised: ``SlipRelaxation`` keeps the states of n tyres.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from observer.tyre.mf62_scalar import tyre_scalar

SIGMA_MIN_M = 1e-6   # below this relaxation length the slip is taken as instantaneous


@njit(cache=True)
def relax_step(state, target, speed_mps, sigma_m, dt_s):
    """One exact step of d(state)/dt = (target - state) |speed| / sigma, target held over dt."""
    if sigma_m <= SIGMA_MIN_M:
        return target
    decay = math.exp(-abs(speed_mps) * dt_s / sigma_m)
    return target + (state - target) * decay


# cache=False: numba's disk cache would not notice a change of tyre_scalar in another file (a stale
# cache); compiling this caller takes ~0.4 s and reuses tyre_scalar's own cache.
@njit(cache=False)
def transient_tyre_step(pvec, state, fz, kappa_ss, alpha_ss, gamma, vx, pressure, dt_s):
    """Forces at the lagged slips in ``state`` (float64[2]: kappa', alpha'), then advance ``state``.

    Returns (fx, fy, mx, my, mz, sigmax, sigmay, re) of ``tyre_scalar`` (ISO-W, limits applied).
    The relaxation lengths depend on Fz, gamma and pressure only, so this one evaluation gives both.
    """
    fx, fy, mx, my, mz, sigmax, sigmay, re = tyre_scalar(pvec, fz, state[0], state[1], gamma, vx, pressure)
    state[0] = relax_step(state[0], kappa_ss, vx, sigmax, dt_s)
    state[1] = relax_step(state[1], alpha_ss, vx, sigmay, dt_s)
    return fx, fy, mx, my, mz, sigmax, sigmay, re


class SlipRelaxation:
    """Lagged slips of n tyres (numpy). ``step`` returns the new (kappa', alpha') arrays."""

    def __init__(self, n: int = 1, kappa0=0.0, alpha0=0.0):
        self.kappa = np.full(n, kappa0, dtype=np.float64)
        self.alpha = np.full(n, alpha0, dtype=np.float64)

    @staticmethod
    def _decay(vx, sigma, dt):
        sigma = np.asarray(sigma, dtype=np.float64)
        safe = np.where(sigma > SIGMA_MIN_M, sigma, 1.0)
        return np.where(sigma > SIGMA_MIN_M, np.exp(-np.abs(vx) * dt / safe), 0.0)

    def step(self, kappa_ss, alpha_ss, vx, sigmax, sigmay, dt_s: float):
        ax = self._decay(vx, sigmax, dt_s)
        ay = self._decay(vx, sigmay, dt_s)
        self.kappa = kappa_ss + (self.kappa - kappa_ss) * ax
        self.alpha = alpha_ss + (self.alpha - alpha_ss) * ay
        return self.kappa.copy(), self.alpha.copy()
