"""Suspension spring element with preload, top-out spring, bump rubber and hard travel stops (4.5.1, 4.9).

Stroke ``s`` is measured from full extension (m, positive = compressed), as the data logger's stroke
sensors read it (6.6.7, 6.6.8). The force ``F(s)`` is positive when it pushes the unit towards
extension::

    F(s) = k (p + s)                                  main spring, preload length p (4.5.1: F = k(x + p))
         - k_top  max(0, l_top - s)                   top-out spring over the last l_top of extension
         + k_bump b + c_bump b^2,  b = max(0, s - s_b)  bump rubber from onset s_b (Fig. 4.8 non-linearity)
         - k_stop max(0, -s)                          hard stop beyond full extension
         + k_stop max(0, s - s_max)                   hard stop beyond full compression

The thesis imposes the travel limits "by increasing the spring rates greatly, to mimic the effect of
the rubber bumpers" (4.9); k_stop is that rate. It is what sets the fastest poles, so 800 Hz explicit
stepping needs k_stop / m_unsprung well below (2 * 800)^2 (checked in the tests for the CBR600RR set).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from observer.config import ConfigNode

# Packed parameter vector layout (numba-friendly): indices into SpringParams.as_array().
K, PRELOAD, K_TOP, L_TOP, K_BUMP, C_BUMP, S_BUMP, K_STOP, S_MAX = range(9)
N_SPRING = 9


@dataclass(frozen=True)
class SpringParams:
    rate_npm: float
    preload_m: float
    travel_m: float
    topout_rate_npm: float
    topout_length_m: float
    bump_rate_npm: float
    bump_progression_npm2: float
    bump_onset_m: float
    stop_rate_npm: float

    @classmethod
    def from_config(cls, node: ConfigNode) -> "SpringParams":
        travel = node.number("travel_m", gt=0.0)
        p = cls(
            rate_npm=node.number("rate_npm", gt=0.0),
            preload_m=node.number("preload_m", ge=0.0),
            travel_m=travel,
            topout_rate_npm=node.number("topout_rate_npm", ge=0.0),
            topout_length_m=node.number("topout_length_m", ge=0.0, lt=travel),
            bump_rate_npm=node.number("bump_rate_npm", ge=0.0),
            bump_progression_npm2=node.number("bump_progression_npm2", 0.0, ge=0.0),
            bump_onset_m=node.number("bump_onset_m", gt=0.0, le=travel),
            stop_rate_npm=node.number("stop_rate_npm", gt=0.0),
        )
        return p

    def as_array(self) -> np.ndarray:
        a = np.zeros(N_SPRING)
        a[K], a[PRELOAD], a[K_TOP], a[L_TOP] = self.rate_npm, self.preload_m, self.topout_rate_npm, \
            self.topout_length_m
        a[K_BUMP], a[C_BUMP], a[S_BUMP] = self.bump_rate_npm, self.bump_progression_npm2, self.bump_onset_m
        a[K_STOP], a[S_MAX] = self.stop_rate_npm, self.travel_m
        return a

    def force_n(self, stroke_m: float) -> float:
        return float(spring_force_n(stroke_m, self.as_array()))

    def stroke_for_force_m(self, force_n: float) -> float:
        """Inverse of F(s) (F is strictly increasing): the stroke that carries a given static load."""
        return float(spring_stroke_for_force(force_n, self.as_array()))


@njit(cache=True)
def spring_force_n(s, p):
    """F(s) of the module docstring; s stroke from full extension (m), p = SpringParams.as_array()."""
    f = p[K] * (p[PRELOAD] + s)
    if s < p[L_TOP]:
        f -= p[K_TOP] * (p[L_TOP] - s)
    if s > p[S_BUMP]:
        b = s - p[S_BUMP]
        f += p[K_BUMP] * b + p[C_BUMP] * b * b
    if s < 0.0:
        f += p[K_STOP] * s
    elif s > p[S_MAX]:
        f += p[K_STOP] * (s - p[S_MAX])
    return f


@njit(cache=True)
def spring_stroke_for_force(force, p):
    """Solve F(s) = force by bisection (F is strictly increasing in s)."""
    lo, hi = -0.05, p[S_MAX] + 0.05
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if spring_force_n(mid, p) < force:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
