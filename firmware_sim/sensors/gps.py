"""The logger's on-board GPS (6.6.12), antenna on the tail unit (Fig. 6.26), and the 2D gear speed
assistant that calculates the gear channel from engine speed and GPS speed (6.6.3).

GPS: fixes at epochs t_e = t0 + k / rate; each fix holds the antenna's position at t_e plus error and
reaches the logger ``latency_s`` later; the channel holds the last fix received (channels.yaml: hold).
Before the first fix arrives the first fix is held (the receiver had a fix when logging started).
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
from firmware_sim.sensors.truth import TruthSignals, rotation_n_a


class Gps:
    def __init__(self, node, origin, rng: np.random.Generator, extra_latency_s: float = 0.0):
        self.rate = node.number("rate_hz", gt=0)
        self.latency = node.number("latency_s", ge=0) + extra_latency_s
        self.antenna = node.array("antenna_a_m", shape=(3,))
        self.sig_pos = node.number("position_noise_m", ge=0)
        self.sig_walk = node.number("position_walk_m", ge=0)
        self.tau_walk = node.number("position_walk_tau_s", gt=0)
        self.sig_speed = node.number("speed_noise_mps", ge=0)
        self.origin = origin
        self.rng = rng

    def fixes(self, truth: TruthSignals):
        """(epoch times, x, y, speed) of the fixes, at the antenna, with errors."""
        t = truth.t_s
        epochs = np.arange(np.ceil(t[0] * self.rate), np.floor(t[-1] * self.rate) + 1) / self.rate
        yaw, roll = (np.interp(epochs, t, a) for a in (truth.yaw_rad, truth.roll_rad))
        pitch = None if truth.pitch_rad is None else np.interp(epochs, t, truth.pitch_rad)
        r = rotation_n_a(yaw, roll, pitch)
        lever = r @ (self.antenna - truth.position_point)
        x = np.interp(epochs, t, truth.x_m) + lever[:, 0]
        y = np.interp(epochs, t, truth.y_m) + lever[:, 1]
        z = (np.interp(epochs, t, truth.z_m) if truth.z_m is not None else 0.0) + lever[:, 2]
        n = len(epochs)
        a = np.exp(-1.0 / (self.rate * self.tau_walk))
        walk = np.zeros((n, 2))
        drive = self.rng.normal(0.0, self.sig_walk * np.sqrt(1 - a * a), (n, 2))
        walk[0] = self.rng.normal(0.0, self.sig_walk, 2)
        for i in range(1, n):
            walk[i] = a * walk[i - 1] + drive[i]
        white = self.rng.normal(0.0, self.sig_pos, (n, 2))
        speed = np.abs(np.interp(epochs, t, truth.speed_mps) + self.rng.normal(0.0, self.sig_speed, n))
        return epochs, x + walk[:, 0] + white[:, 0], y + walk[:, 1] + white[:, 1], z, speed

    def measure(self, truth: TruthSignals, tick_s: np.ndarray) -> dict[str, np.ndarray]:
        epochs, x, y, z, speed = self.fixes(truth)
        lat, lon, _ = self.origin.enu_to_geodetic(x, y, z)
        arrive = epochs + self.latency
        i = np.clip(np.searchsorted(arrive, tick_s, side="right") - 1, 0, len(epochs) - 1)
        return {"gps_lat_deg": lat[i], "gps_lon_deg": lon[i], "gps_speed_mps": speed[i]}


class GearAssistant:
    def __init__(self, node, drivetrain: Drivetrain):
        src = node.string("speed_source", choices=("gps",))
        self.source = src
        self.r = node.number("rear_rolling_radius_m", gt=0)
        self.tol = node.number("tolerance", gt=0, lt=0.5)
        self.v_min = node.number("min_speed_mps", ge=0)
        self.dt = drivetrain

    def calculate(self, rpm: np.ndarray, speed_mps: np.ndarray) -> np.ndarray:
        expected = np.array([float(self.dt.overall_ratio(g)) for g in range(1, self.dt.n_gears + 1)])
        expected = expected * 60.0 / (2 * np.pi * self.r)            # rpm per (m/s) in each gear
        ratio = rpm / np.maximum(speed_mps, 1e-6)
        rel = np.abs(ratio[:, None] / expected[None, :] - 1.0)
        best = np.argmin(rel, axis=1)
        ok = (rel[np.arange(len(rpm)), best] < self.tol) & (speed_mps >= self.v_min)
        gear = np.where(ok, best + 1, 0).astype(float)
        # hold the last recognised gear through unrecognised samples
        idx = np.where(ok, np.arange(len(rpm)), -1)
        idx = np.maximum.accumulate(idx)
        return np.where(idx >= 0, gear[np.maximum(idx, 0)], 0.0)
