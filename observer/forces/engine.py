"""Engine torque map, gearbox, primary and final drive, clutch (4.7, 6.6.3, Table 6.1).

Torque map (4.7). Crankshaft torque T_e(n, theta) from engine speed n (rpm) and throttle theta (0..1):

    T_wot(n)     wide-open-throttle curve (table over rpm, held beyond its ends)
    T_closed(n)  closed throttle, linear in rpm through its values at 4,000 and 15,500 rpm (the ends of
                 the WOT table), fitted by the thesis to the 4th-gear coast-down; extended linearly
                 outside that range (the coast-down runs down to 3,000 rpm)
    T_e = T_closed(n) + f(theta) (T_wot(n) - T_closed(n))

with f(theta) the typical "percentage of engine torque vs throttle position" curve (Fig. 4.21, OptimumG)
used by the thesis to interpolate the part-throttle map (Fig. 4.22). Above the rev limiter the fuel is cut
and T_e = T_closed.

Drive line (Table 6.1 reads "Drive | Driven" teeth; each ratio is driven / drive, i.e. input speed over
output speed): primary 76/36 = 2.111, gears 32/12, 31/16, 29/18, 31/22, 29/23, 28/24, final 42/14 = 3.0.
Overall ratio crank : rear wheel N_g = primary * gear_g * final (6.6.3: "rear wheel torque is the engine
torque divided by the primary, gearbox and final drive gear ratios", the ratios there as drive/driven).

    rear-wheel drive torque  T_rw = eta * N_g * T_e        (clutch engaged, gear g >= 1; eta on T_e > 0
                             only: the closed-throttle curve is fitted at the wheel, losses included)
    engine speed             n = 60 / (2 pi) * N_g * u6     (u6 rear wheel spin, rad/s)

Clutch: engaged (1) or freewheeling (0) - "clutch engaged or freewheeling" (issue 5); partial slip is
not modelled. Freewheeling or neutral gives T_rw = 0 and the engine runs at its own (caller-supplied)
speed. The crank inertia reflected to the wheel when engaged is a mass-matrix term (crank.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from observer.config import ConfigNode
from observer.forces.tables import check_table, interp1_clamp

RPM_PER_RADPS = 60.0 / (2.0 * math.pi)


def tooth_counts(node: ConfigNode) -> tuple[tuple[int, int], tuple[tuple[int, int], ...], tuple[int, int]]:
    """(primary, gears, final) as (drive, driven) teeth from a Table 6.1 section with the keys
    primary_drive_driven, gears_drive_driven (1st gear first) and final_drive_driven."""
    def pair(v, key: str) -> tuple[int, int]:
        if (not isinstance(v, list) or len(v) != 2
                or not all(isinstance(t, int) and not isinstance(t, bool) and t > 0 for t in v)):
            raise node.error(key, "[drive_teeth, driven_teeth] (two positive integers)", v)
        return int(v[0]), int(v[1])
    gears_node = node.raw("gears_drive_driven")
    if not isinstance(gears_node, list) or not gears_node:
        raise node.error("gears_drive_driven", "a list of [drive, driven] teeth, 1st gear first", gears_node)
    gears = tuple(pair(g, f"gears_drive_driven[{i}]") for i, g in enumerate(gears_node))
    return (pair(node.raw("primary_drive_driven"), "primary_drive_driven"), gears,
            pair(node.raw("final_drive_driven"), "final_drive_driven"))


@dataclass(frozen=True)
class GearboxParams:
    primary: tuple[int, int]          # (drive, driven) teeth
    gears: tuple[tuple[int, int], ...]
    final: tuple[int, int]
    efficiency: float

    @classmethod
    def from_config(cls, node: ConfigNode) -> "GearboxParams":
        primary, gears, final = tooth_counts(node)
        return cls(primary, gears, final, node.number("efficiency", gt=0.0, le=1.0))

    @property
    def primary_ratio(self) -> float:
        return self.primary[1] / self.primary[0]

    @property
    def final_ratio(self) -> float:
        return self.final[1] / self.final[0]

    def gear_ratio(self, gear: int) -> float:
        if not 1 <= gear <= len(self.gears):
            raise ValueError(f"gear {gear} outside 1..{len(self.gears)}")
        d, n = self.gears[gear - 1]
        return n / d

    def overall_ratio(self, gear: int) -> float:
        """Crank revolutions per rear-wheel revolution in this gear."""
        return self.primary_ratio * self.gear_ratio(gear) * self.final_ratio

    def overall_ratios(self) -> np.ndarray:
        """[0 (neutral), N_1, ..., N_6]: index by gear number."""
        return np.array([0.0] + [self.overall_ratio(g) for g in range(1, len(self.gears) + 1)])

    def engine_rpm_from_wheel(self, u6_radps, gear: int):
        return RPM_PER_RADPS * self.overall_ratio(gear) * np.asarray(u6_radps)

    def wheel_radps_from_rpm(self, rpm, gear: int):
        return np.asarray(rpm) / (RPM_PER_RADPS * self.overall_ratio(gear))


@dataclass(frozen=True)
class EngineParams:
    wot_rpm: np.ndarray
    wot_torque_nm: np.ndarray
    closed_rpm: np.ndarray            # two points (4,000 and 15,500 rpm)
    closed_torque_nm: np.ndarray
    throttle: np.ndarray              # 0..1
    torque_fraction: np.ndarray       # 0..1, f(theta)
    limiter_rpm: float
    idle_rpm: float

    @classmethod
    def from_config(cls, node: ConfigNode) -> "EngineParams":
        wot = node.child("wide_open")
        rpm, tq = check_table(wot, "rpm", "torque_nm", min_points=3)
        closed = node.child("closed_throttle")
        crpm, ctq = check_table(closed, "rpm", "torque_nm", min_points=2)
        if crpm.shape[0] != 2:
            raise closed.error("rpm", "two engine speeds (closed-throttle torque is linear in rpm, 4.7)",
                               crpm.tolist())
        part = node.child("part_throttle")
        th, fr = check_table(part, "throttle", "torque_fraction", min_points=2)
        if abs(th[0]) > 1e-12 or abs(th[-1] - 1.0) > 1e-12 or abs(fr[0]) > 1e-12 or abs(fr[-1] - 1) > 1e-12:
            raise part.error("throttle", "a curve from (0, 0) to (1, 1)", [th.tolist(), fr.tolist()])
        if np.any(np.diff(fr) < 0):
            raise part.error("torque_fraction", "a non-decreasing fraction", fr.tolist())
        return cls(rpm, tq, crpm, ctq, th, fr, node.number("limiter_rpm", gt=0.0),
                   node.number("idle_rpm", gt=0.0))

    def torque_nm(self, rpm: float, throttle: float) -> float:
        return float(engine_torque_nm(rpm, throttle, self.wot_rpm, self.wot_torque_nm, self.closed_rpm,
                                      self.closed_torque_nm, self.throttle, self.torque_fraction,
                                      self.limiter_rpm))

    def closed_torque_nm_at(self, rpm) -> np.ndarray:
        r0, r1 = self.closed_rpm
        t0, t1 = self.closed_torque_nm
        return t0 + (np.asarray(rpm, float) - r0) * (t1 - t0) / (r1 - r0)


@njit(cache=True)
def engine_torque_nm(rpm, throttle, wot_rpm, wot_tq, c_rpm, c_tq, th, frac, limiter_rpm):
    """Crankshaft torque T_e (N m) at engine speed rpm and throttle 0..1 (4.7)."""
    t_closed = c_tq[0] + (rpm - c_rpm[0]) * (c_tq[1] - c_tq[0]) / (c_rpm[1] - c_rpm[0])
    if rpm >= limiter_rpm:
        return t_closed
    thr = min(max(throttle, 0.0), 1.0)
    f = interp1_clamp(th, frac, thr)
    return t_closed + f * (interp1_clamp(wot_rpm, wot_tq, rpm) - t_closed)
