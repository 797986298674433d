"""Table look-up kernels shared by the force modules (numba scalar code for the 800 Hz path).

All tables are strictly increasing abscissae with ordinates of the same length. Two behaviours at the
ends, chosen per table by the caller and stated where it is used:

* ``interp1_linext``: linear inside, *linear extrapolation* of the end segments outside (damper tables:
  a damper keeps its high-speed slope; 4.5.1 tables are measured only up to some speed);
* ``interp1_clamp``: linear inside, held constant outside (engine torque vs rpm at WOT, throttle maps).

``interp2_lin_x_clampy`` is the rear damping-torque table of 4.5.1: bilinear over (q2, shock speed),
linear extrapolation along the speed axis, clamped along q2 (the q2 grid covers the full travel plus
margins, beyond which the hard stops dominate anyway).
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _segment(xs, x):
    """Index i of the segment [xs[i], xs[i+1]] used for x (end segments for x outside)."""
    n = xs.shape[0]
    if x <= xs[0]:
        return 0
    if x >= xs[n - 1]:
        return n - 2
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def interp1_linext(xs, ys, x):
    """Piecewise-linear y(x), end segments extended linearly beyond the table."""
    i = _segment(xs, x)
    t = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i] + t * (ys[i + 1] - ys[i])


@njit(cache=True)
def interp1_clamp(xs, ys, x):
    """Piecewise-linear y(x), held at the end values beyond the table."""
    n = xs.shape[0]
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    i = _segment(xs, x)
    t = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i] + t * (ys[i + 1] - ys[i])


@njit(cache=True)
def interp2_lin_x_clampy(ys, xs, table, y, x):
    """Bilinear table[i_y, i_x] at (y, x): y clamped to its grid, x linearly extrapolated."""
    ny = ys.shape[0]
    if y <= ys[0]:
        j, u = 0, 0.0
    elif y >= ys[ny - 1]:
        j, u = ny - 2, 1.0
    else:
        j = _segment(ys, y)
        u = (y - ys[j]) / (ys[j + 1] - ys[j])
    i = _segment(xs, x)
    t = (x - xs[i]) / (xs[i + 1] - xs[i])
    a = table[j, i] + t * (table[j, i + 1] - table[j, i])
    b = table[j + 1, i] + t * (table[j + 1, i + 1] - table[j + 1, i])
    return a + u * (b - a)


@njit(cache=True)
def smooth_sign(v, v_eps):
    """sign(v) made continuous over |v| < v_eps (linear ramp): friction-type forces near standstill."""
    if v >= v_eps:
        return 1.0
    if v <= -v_eps:
        return -1.0
    return v / v_eps


def check_table(node, key_x: str, key_y: str, *, min_points: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Read a 1-D table (x strictly increasing, y same length) from a ConfigNode, with clear errors."""
    xs = node.array(key_x, ndim=1, increasing=True)
    ys = node.array(key_y, ndim=1)
    if xs.shape[0] < min_points:
        raise node.error(key_x, f"at least {min_points} points", xs.tolist())
    if ys.shape != xs.shape:
        raise node.error(key_y, f"{xs.shape[0]} values (one per '{key_x}' entry)", f"{ys.shape[0]} values")
    return np.ascontiguousarray(xs, dtype=np.float64), np.ascontiguousarray(ys, dtype=np.float64)


def check_damper_table(node, key_v: str = "speed_mps", key_f: str = "force_n") -> tuple[np.ndarray, np.ndarray]:
    """A damper curve: force with the sign of the speed, zero at zero speed, non-decreasing."""
    v, f = check_table(node, key_v, key_f, min_points=3)
    if np.any(f * v < 0) or np.any((v == 0) & (f != 0)) or np.any(np.diff(f) < 0):
        raise node.error(key_f, "a damper curve: non-decreasing, with the sign of the speed, 0 at rest",
                         f.tolist())
    return v, f
