"""Speeds from pulse timing: wheel speeds (6 / 4 disc bolts), engine speed (12-tooth crank wheel),
gearbox output shaft (6th gear wheel). Thesis 6.5.2, 6.6.1, 6.6.5, 6.6.6.

A Hall or inductive sensor gives an edge each time a tooth (bolt) passes: at cumulative angles
theta_k = k * 2 pi / N + e_(k mod N), e = the fixed spacing error of each tooth. Edge times are found by
linear interpolation of the truth angle between its 1600 Hz samples (the angle is smooth at that rate:
the error is O(alpha dt^2), far below the timer resolution) and rounded to the interface's timer
resolution. Edges within ``debounce_s`` of the previous accepted edge are ignored (the channel's
spurious-pulse timeout, 6.5.2).

At each logger tick t the channel reports the speed from the period between the last two accepted
edges before t, holding it until the next edge; when the last edge is older than ``zero_timeout_s``
the channel reads 0. This is why the measurement is quantised and lagged at low speed: a front wheel
at 5 rad/s gives an edge only every 0.21 s.

    omega = (2 pi / N) / (t_last - t_previous)          (rad/s; x 60 / 2 pi for rpm)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PulseSpeedSensor:
    pulses_per_rev: int
    debounce_s: float
    zero_timeout_s: float
    timer_resolution_s: float
    tooth_angle_error_rad: tuple[float, ...] = ()   # per tooth, fixed (drawn once per seed)

    @property
    def pitch_rad(self) -> float:
        return 2.0 * np.pi / self.pulses_per_rev

    def edge_times(self, t_s: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
        """Times at which the (cumulative) angle crosses a tooth. The sensor cannot tell the direction."""
        t = np.asarray(t_s, dtype=float)
        th = np.asarray(angle_rad, dtype=float)
        p = self.pitch_rad
        err = np.asarray(self.tooth_angle_error_rad, dtype=float)
        if err.size == 0:
            err = np.zeros(self.pulses_per_rev)
        # count of teeth passed; with a tooth error the k-th edge sits at k p + err[k mod N]
        k_lo = int(np.floor(np.min(th) / p)) - 1
        k_hi = int(np.ceil(np.max(th) / p)) + 1
        k = np.arange(k_lo, k_hi + 1)
        edges_angle = k * p + err[np.mod(k, self.pulses_per_rev)]
        order = np.argsort(edges_angle)
        edges_angle = edges_angle[order]
        # a crossing of edge angle a happens in every interval [th_j, th_j+1] that brackets it
        lo = np.minimum(th[:-1], th[1:])
        hi = np.maximum(th[:-1], th[1:])
        i_start = np.searchsorted(edges_angle, lo, side="right")
        i_end = np.searchsorted(edges_angle, hi, side="right")
        cnt = i_end - i_start
        if cnt.sum() == 0:
            return np.empty(0)
        j = np.repeat(np.arange(len(th) - 1), cnt)
        first = np.cumsum(cnt) - cnt                          # position of each interval's first edge
        idx = np.repeat(i_start, cnt) + (np.arange(cnt.sum()) - np.repeat(first, cnt))
        a = edges_angle[idx]
        frac = (a - th[j]) / (th[j + 1] - th[j])
        te = t[j] + frac * (t[j + 1] - t[j])
        te = np.sort(te)
        if self.timer_resolution_s > 0:
            te = np.round(te / self.timer_resolution_s) * self.timer_resolution_s
        return te

    def debounce(self, te: np.ndarray, last: float | None = None) -> np.ndarray:
        """Drop edges within debounce_s of the previous accepted one (``last``: carried from before)."""
        if te.size == 0 or self.debounce_s <= 0:
            return te
        keep = np.ones(te.size, dtype=bool)
        start = 0
        if last is None:
            last, start = te[0], 1
        for i in range(start, te.size):
            if te[i] - last < self.debounce_s:
                keep[i] = False
            else:
                last = te[i]
        return te[keep]

    def speed_at(self, tick_s: np.ndarray, edges: np.ndarray) -> np.ndarray:
        """Angular speed (rad/s) the channel reports at each tick from the accepted edges."""
        tick = np.asarray(tick_s, dtype=float)
        i = np.searchsorted(edges, tick, side="right") - 1      # last edge at or before the tick
        out = np.zeros_like(tick)
        ok = i >= 1
        last = edges[np.maximum(i, 0)] if edges.size else np.zeros_like(tick)
        prev = edges[np.maximum(i - 1, 0)] if edges.size else np.zeros_like(tick)
        period = last - prev
        ok &= period > 0
        ok &= (tick - last) <= self.zero_timeout_s
        out[ok] = self.pitch_rad / period[ok]
        return out

    def measure(self, t_s, angle_rad, tick_s) -> np.ndarray:
        """Whole-record measurement (the same as one chunk through a PulseChannel)."""
        return PulseChannel(self).process(t_s, angle_rad, tick_s)


class PulseChannel:
    """The channel's state between chunks: the last truth sample (so the interval across the chunk
    boundary is searched for edges) and the last two accepted edges (period, debounce, timeout)."""

    def __init__(self, sensor: PulseSpeedSensor):
        self.sensor = sensor
        self._last_sample: tuple[float, float] | None = None
        self._edges = np.empty(0)

    def process(self, t_s, angle_rad, tick_s) -> np.ndarray:
        t = np.asarray(t_s, dtype=float)
        th = np.asarray(angle_rad, dtype=float)
        if self._last_sample is not None:
            t = np.concatenate([[self._last_sample[0]], t])
            th = np.concatenate([[self._last_sample[1]], th])
        self._last_sample = (float(t[-1]), float(th[-1]))
        last = float(self._edges[-1]) if self._edges.size else None
        new = self.sensor.debounce(self.sensor.edge_times(t, th), last) if len(t) > 1 else np.empty(0)
        edges = np.concatenate([self._edges, new])
        self._edges = edges[-2:]
        return self.sensor.speed_at(tick_s, edges)


def pulse_sensor_from_config(node, rng: np.random.Generator | None) -> PulseSpeedSensor:
    n = node.integer("pulses_per_rev", ge=1)
    sd = np.radians(node.number("tooth_angle_error_deg_rms", ge=0))
    err = tuple(rng.normal(0.0, sd, n)) if (sd > 0 and rng is not None) else ()
    return PulseSpeedSensor(n, node.number("debounce_s", ge=0), node.number("zero_timeout_s", gt=0),
                            node.number("timer_resolution_s", ge=0), err)
