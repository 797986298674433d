"""Innovation and NIS bookkeeping per measured channel, with chi-square bounds.

For a consistent filter the innovation nu_k (measured minus predicted measurement, prior) of a
channel with d measured components has covariance S_k, and the normalised innovation squared

    NIS_k = nu_k^T S_k^-1 nu_k  ~  chi2(d)                       (Bar-Shalom et al. 2001, 5.4)

Single-step two-sided (1 - alpha) bounds: [chi2.ppf(alpha/2, d), chi2.ppf(1 - alpha/2, d)].
The mean over a window of N independent steps: N * mean ~ chi2(N d), so the mean lies inside
[chi2.ppf(alpha/2, N d) / N, chi2.ppf(1 - alpha/2, N d) / N]. 800 Hz innovations of a smooth model
are correlated over a few samples; pass ``decimate`` (keep every k-th sample) for an honest N.
The same formulas as observer.discovery.residuals.nis_check, which consumes the exported columns.

Exported columns (``InnovationLog.columns()``), one per channel name c:
    innov_<c>       innovation, the channel's SI unit
    innov_var_<c>   its predicted variance S (unit^2)
    nis_<c>         NIS (dimensionless)
    innov_used_<c>  1 if the measurement was used in the update, 0 if gated out

For live monitoring (daemon status) ``RunningNis`` keeps the trailing mean in a ring buffer; its
numba core ``running_nis_update`` is allocation-free.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.stats import chi2


#: The observer's innovation channels and their dof: the C rows (output_matrix.MEASUREMENT_NAMES)
#: plus the joint two-wheel innovation of the wheel-speed KF.
OBSERVER_CHANNELS: dict[str, int] = {
    "fork": 1, "swingarm": 1, "wx": 1, "wz": 1, "wy": 1,
    "wheel_front": 1, "wheel_rear": 1, "wheels": 2, "roll": 1,
}


def nis_sample_bounds(dof: int, alpha: float = 0.05) -> tuple[float, float]:
    """Two-sided (1 - alpha) bounds on one NIS sample of a dof-dimensional channel."""
    return float(chi2.ppf(alpha / 2, dof)), float(chi2.ppf(1 - alpha / 2, dof))


def nis_mean_bounds(dof: int, n: int, alpha: float = 0.05) -> tuple[float, float]:
    """Two-sided (1 - alpha) bounds on the mean of n independent NIS samples."""
    if n < 1:
        raise ValueError("nis_mean_bounds: n must be >= 1")
    return float(chi2.ppf(alpha / 2, n * dof) / n), float(chi2.ppf(1 - alpha / 2, n * dof) / n)


def nis_scalar(innovation, variance):
    """nu^2 / S for scalar channels (numpy arrays or floats)."""
    return np.asarray(innovation, float) ** 2 / np.asarray(variance, float)


def nis_vector(innovation: np.ndarray, S: np.ndarray) -> float:
    """nu^T S^-1 nu for one vector innovation."""
    nu = np.asarray(innovation, float)
    return float(nu @ np.linalg.solve(np.asarray(S, float), nu))


def windowed_mean(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over `window` samples, same length as x (the first window-1 use fewer)."""
    x = np.asarray(x, float)
    c = np.cumsum(np.concatenate([[0.0], x]))
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)


@dataclass(frozen=True)
class NisReport:
    """Consistency of one channel's NIS series."""
    channel: str
    dof: int
    n: int                              # samples used (after decimation)
    mean_nis: float
    mean_bounds: tuple[float, float]
    sample_bounds: tuple[float, float]
    fraction_outside_sample: float      # expected ~ alpha for a consistent filter
    window: int
    window_bounds: tuple[float, float]  # bounds on a window's mean
    fraction_outside_window: float      # of (non-overlapping) windows whose mean is out of bounds

    @property
    def consistent(self) -> bool:
        return self.mean_bounds[0] <= self.mean_nis <= self.mean_bounds[1]


def nis_report(nis: np.ndarray, dof: int, *, channel: str = "", alpha: float = 0.05,
               window: int = 100, decimate: int = 1) -> NisReport:
    e = np.asarray(nis, float)[:: max(1, int(decimate))]
    e = e[np.isfinite(e)]
    n = len(e)
    if n == 0:
        raise ValueError(f"nis_report({channel!r}): no finite NIS values")
    window = int(max(1, min(window, n)))
    lo_s, hi_s = nis_sample_bounds(dof, alpha)
    lo_w, hi_w = nis_mean_bounds(dof, window, alpha)
    m = n // window
    means = e[: m * window].reshape(m, window).mean(axis=1)
    return NisReport(
        channel, int(dof), n, float(e.mean()), nis_mean_bounds(dof, n, alpha), (lo_s, hi_s),
        float(np.mean((e < lo_s) | (e > hi_s))), window, (lo_w, hi_w),
        float(np.mean((means < lo_w) | (means > hi_w))))


class InnovationLog:
    """Per-step innovations of named channels, growing arrays (for offline runs and the estimate CSV).

    ``channels``: mapping name -> dof (1 for a scalar channel).
    ``record(name, innovation, variance, used=True)`` for scalar channels; ``record_vector(name, nu,
    S, used)`` for a vector channel (stores NIS and the first component's innovation and variance).
    ``end_step()`` closes one sample; a channel not recorded in a step gets NaN.
    """

    def __init__(self, channels: dict[str, int], capacity: int = 8192):
        if not channels:
            raise ValueError("InnovationLog needs at least one channel")
        self.channels = dict(channels)
        self._n = 0
        self._cap = max(16, int(capacity))
        self._data = {c: np.full((self._cap, 4), np.nan) for c in self.channels}
        self._row = {c: np.full(4, np.nan) for c in self.channels}

    def __len__(self) -> int:
        return self._n

    def record(self, name: str, innovation: float, variance: float, used: bool = True) -> None:
        row = self._row_of(name)
        row[0], row[1] = innovation, variance
        row[2] = innovation * innovation / variance if variance > 0 else np.nan
        row[3] = 1.0 if used else 0.0

    def record_vector(self, name: str, innovation: np.ndarray, S: np.ndarray, used: bool = True) -> None:
        row = self._row_of(name)
        row[0], row[1] = float(innovation[0]), float(S[0, 0])
        row[2] = nis_vector(innovation, S)
        row[3] = 1.0 if used else 0.0

    def _row_of(self, name: str) -> np.ndarray:
        try:
            return self._row[name]
        except KeyError:
            raise KeyError(f"InnovationLog: unknown channel {name!r} (known: {', '.join(self.channels)})") from None

    def end_step(self) -> None:
        if self._n == self._cap:
            self._cap *= 2
            for c, a in self._data.items():
                b = np.full((self._cap, 4), np.nan)
                b[: self._n] = a[: self._n]
                self._data[c] = b
        for c, row in self._row.items():
            self._data[c][self._n] = row
            row[:] = np.nan
        self._n += 1

    def nis(self, name: str) -> np.ndarray:
        return self._data[name][: self._n, 2].copy()

    def columns(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for c, a in self._data.items():
            a = a[: self._n]
            out[f"innov_{c}"] = a[:, 0].copy()
            out[f"innov_var_{c}"] = a[:, 1].copy()
            out[f"nis_{c}"] = a[:, 2].copy()
            out[f"innov_used_{c}"] = a[:, 3].copy()
        return out

    def report(self, alpha: float = 0.05, window: int = 100, decimate: int = 1) -> dict[str, NisReport]:
        return {c: nis_report(self.nis(c), dof, channel=c, alpha=alpha, window=window, decimate=decimate)
                for c, dof in self.channels.items() if np.isfinite(self.nis(c)).any()}


@njit(cache=True)
def running_nis_update(buf, state, value):
    """Push value into ring buffer buf; state = [sum, count, head]. Returns the trailing mean.
    A NaN (no new measurement, e.g. a held pulse-sensor sample) is not pushed."""
    if value != value:
        return state[0] / state[1] if state[1] > 0 else np.nan
    n = buf.shape[0]
    head = int(state[2])
    if state[1] >= n:
        state[0] -= buf[head]
    else:
        state[1] += 1.0
    buf[head] = value
    state[0] += value
    state[2] = (head + 1) % n
    return state[0] / state[1]


class RunningNis:
    """Trailing-window mean NIS of one channel with its chi-square bounds (live monitoring)."""

    def __init__(self, dof: int, window: int, alpha: float = 0.05):
        self.dof = int(dof)
        self.window = int(window)
        self.bounds = nis_mean_bounds(dof, window, alpha)
        self._buf = np.zeros(self.window)
        self._state = np.zeros(3)
        self.mean = float("nan")

    def update(self, nis: float) -> float:
        self.mean = float(running_nis_update(self._buf, self._state, nis))
        return self.mean

    @property
    def full(self) -> bool:
        return self._state[1] >= self.window

    @property
    def inside(self) -> bool:
        """True while the window is not yet full or its mean is within the bounds."""
        return (not self.full) or (self.bounds[0] <= self.mean <= self.bounds[1])
