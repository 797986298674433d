"""The logger's on-board GPS (6.6.12), antenna on the tail unit (Fig. 6.26), and the 2D gear speed
assistant that calculates the gear channel from engine speed and GPS speed (6.6.3).

GPS: fixes at epochs t_e = k / rate; each fix holds the antenna's position at t_e plus error and
reaches the logger ``latency_s`` later; the channel holds the last fix received (channels.yaml: hold).
When logging starts the channel holds a fix of the first sample (the receiver had a fix already).
Antenna position: p_ant = p + R(yaw, roll, pitch) (r_ant - r_p), R = Rz Rx Ry, p = (x_m, y_m, z_m) the
position of the point r_p = truth.position_point (truth.py).
Position error per axis: white (``position_noise_m``) + first-order Gauss-Markov
(``position_walk_m``, ``position_walk_tau_s``). Speed: horizontal ground speed + white noise.

Gear assistant: at each tick the ratio rpm / v_gps is compared with each gear's
overall_ratio * 60 / (2 pi r_roll); a gear within ``tolerance`` is taken, otherwise (clutch pulled,
shifting, wheel spin, too slow) the last gear is held; 0 until the first recognised gear.
"""
from __future__ import annotations

import numpy as np

from firmware_sim.drivetrain import Drivetrain
from observer.forces.engine import RPM_PER_RADPS
from firmware_sim.sensors.truth import TruthSignals, rotation_n_a


class Gps:
    """Stateful: ``process(truth_chunk, ticks)`` for consecutive chunks; one chunk = the whole record.
    Noise streams: walk, white and speed each from their own generator, drawn fix by fix in order,
    so the result does not depend on how the record is chunked."""

    def __init__(self, node, origin, rngs: tuple[np.random.Generator, np.random.Generator, np.random.Generator]):
        self.rate = node.number("rate_hz", gt=0)
        self.latency = node.number("latency_s", ge=0)
        self.antenna = node.array("antenna_a_m", shape=(3,))
        self.sig_pos = node.number("position_noise_m", ge=0)
        self.sig_walk = node.number("position_walk_m", ge=0)
        self.tau_walk = node.number("position_walk_tau_s", gt=0)
        self.sig_speed = node.number("speed_noise_mps", ge=0)
        self.origin = origin
        self.rng_walk, self.rng_white, self.rng_speed = rngs
        self._walk: np.ndarray | None = None
        self._next_k: int | None = None          # index of the next epoch k / rate
        self._last: TruthSignals | None = None   # last truth sample (interpolation across chunks)
        self._pending = np.empty((0, 4))         # fixes not yet arrived: arrive time, lat, lon, speed
        self._current: np.ndarray | None = None  # lat, lon, speed on the channel now

    def _fixes(self, truth: TruthSignals, epochs: np.ndarray) -> np.ndarray:
        """(m, 3) lat, lon, speed of the fixes at the antenna at the given epochs, with errors."""
        t = truth.t_s
        yaw, roll = (np.interp(epochs, t, a) for a in (truth.yaw_rad, truth.roll_rad))
        pitch = None if truth.pitch_rad is None else np.interp(epochs, t, truth.pitch_rad)
        r = rotation_n_a(yaw, roll, pitch)
        lever = r @ (self.antenna - truth.position_point)
        x = np.interp(epochs, t, truth.x_m) + lever[:, 0]
        y = np.interp(epochs, t, truth.y_m) + lever[:, 1]
        z = (np.interp(epochs, t, truth.z_m) if truth.z_m is not None else 0.0) + lever[:, 2]
        m = len(epochs)
        a = np.exp(-1.0 / (self.rate * self.tau_walk))
        walk = np.empty((m, 2))
        for i in range(m):                       # first-order Gauss-Markov, one draw per fix
            if self._walk is None:
                self._walk = self.rng_walk.normal(0.0, self.sig_walk, 2)
            else:
                self._walk = a * self._walk + self.rng_walk.normal(0.0, self.sig_walk * np.sqrt(1 - a * a), 2)
            walk[i] = self._walk
        white = self.rng_white.normal(0.0, self.sig_pos, (m, 2))
        speed = np.abs(np.interp(epochs, t, truth.speed_mps) + self.rng_speed.normal(0.0, self.sig_speed, m))
        lat, lon, _ = self.origin.enu_to_geodetic(x + walk[:, 0] + white[:, 0], y + walk[:, 1] + white[:, 1], z)
        return np.column_stack([lat, lon, speed])

    def process(self, truth: TruthSignals, tick_s: np.ndarray) -> dict[str, np.ndarray]:
        span = truth if self._last is None else self._last.concat(truth)
        if self._next_k is None:
            # the receiver had a fix when logging started: the fix of the first sample is on the channel
            self._current = self._fixes(span, span.t_s[:1])[0]
            self._next_k = int(np.floor(span.t_s[0] * self.rate + 1e-9)) + 1
        k_end = int(np.floor(span.t_s[-1] * self.rate + 1e-9))
        if k_end >= self._next_k:
            epochs = np.arange(self._next_k, k_end + 1) / self.rate
            fixes = self._fixes(span, epochs)
            self._pending = np.vstack([self._pending, np.column_stack([epochs + self.latency, fixes])])
            self._next_k = k_end + 1
        self._last = truth.slice(truth.n - 1, truth.n)
        out = np.empty((len(tick_s), 3))
        arrive = self._pending[:, 0]
        idx = np.searchsorted(arrive, tick_s, side="right") - 1
        for i, j in enumerate(idx):
            out[i] = self._current if j < 0 else self._pending[j, 1:]
        n_arrived = int(np.searchsorted(arrive, tick_s[-1], side="right")) if len(tick_s) else 0
        if n_arrived:
            self._current = self._pending[n_arrived - 1, 1:]
            self._pending = self._pending[n_arrived:]
        return {"gps_lat_deg": out[:, 0], "gps_lon_deg": out[:, 1], "gps_speed_mps": out[:, 2]}


class GearAssistant:
    def __init__(self, node, drivetrain: Drivetrain):
        src = node.string("speed_source", choices=("gps",))
        self.source = src
        self.r = node.number("rear_rolling_radius_m", gt=0)
        self.tol = node.number("tolerance", gt=0, lt=0.5)
        self.v_min = node.number("min_speed_mps", ge=0)
        self.dt = drivetrain
        self._gear = 0.0
        # rpm per (m/s) in each gear, once: the logger's table
        self.expected = np.array([float(drivetrain.overall_ratio(g)) for g in range(1, drivetrain.n_gears + 1)]
                                 ) * RPM_PER_RADPS / self.r

    def calculate(self, rpm: np.ndarray, speed_mps: np.ndarray) -> np.ndarray:
        """Gear per tick; the last recognised gear is carried between calls (chunks)."""
        expected = self.expected
        ratio = rpm / np.maximum(speed_mps, 1e-6)
        rel = np.abs(ratio[:, None] / expected[None, :] - 1.0)
        best = np.argmin(rel, axis=1)
        ok = (rel[np.arange(len(rpm)), best] < self.tol) & (speed_mps >= self.v_min)
        gear = np.where(ok, best + 1, 0).astype(float)
        # hold the last recognised gear through unrecognised samples
        idx = np.maximum.accumulate(np.where(ok, np.arange(len(rpm)), -1))
        out = np.where(idx >= 0, gear[np.maximum(idx, 0)], self._gear)
        if len(out):
            self._gear = float(out[-1])
        return out
