"""TC and both ABS channels together, from the observer's wheel-speed and axle-speed estimates.

One call per 800 Hz step: slip ratios relative to the axle speeds (`slip.py`), the TC torque
reduction at the rear wheel (N m) and the front and rear brake-torque factors (dimensionless).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from observer.config import config_path, load_yaml
from observer.control.abs import AntiLockBrake
from observer.control.slip import slip_ratio
from observer.control.tc import TractionControl


@dataclass
class CrashAvoidanceOutput:
    """Field names are the observer's estimate names (observer/api.py ESTIMATE_NAMES)."""
    slip_ratio_front: float
    slip_ratio_rear: float
    tc_torque_reduction_nm: float
    abs_front_factor: float
    abs_rear_factor: float

    def as_estimates(self) -> dict[str, float]:
        return dict(self.__dict__)


class CrashAvoidance:
    def __init__(self, tc: TractionControl, abs_front: AntiLockBrake, abs_rear: AntiLockBrake,
                 min_speed_mps: float):
        self.tc = tc
        self.abs_front = abs_front
        self.abs_rear = abs_rear
        self.min_speed_mps = float(min_speed_mps)

    @classmethod
    def from_config(cls, path: str | Path | None = None) -> "CrashAvoidance":
        node = load_yaml(path or config_path("tc_abs.yaml"))
        abs_node = node.child("abs")
        kabs = abs_node.number("kabs", gt=0)
        min_factor = abs_node.number("min_factor", ge=0, lt=1)
        return cls(TractionControl.from_config(node.child("traction_control")),
                   AntiLockBrake.from_config(abs_node.child("front"), kabs, min_factor),
                   AntiLockBrake.from_config(abs_node.child("rear"), kabs, min_factor),
                   node.child("slip").number("min_speed_mps", gt=0))

    def reset(self) -> None:
        self.tc.reset()
        self.abs_front.reset()
        self.abs_rear.reset()

    def step(self, wheel_front_radps: float, wheel_rear_radps: float,
             rolling_radius_front_m: float, rolling_radius_rear_m: float,
             axle_speed_front_mps: float, axle_speed_rear_mps: float,
             roll_rad: float, fork_extension_m: float) -> CrashAvoidanceOutput:
        kf = float(slip_ratio(wheel_front_radps, rolling_radius_front_m, axle_speed_front_mps,
                              self.min_speed_mps))
        kr = float(slip_ratio(wheel_rear_radps, rolling_radius_rear_m, axle_speed_rear_mps,
                              self.min_speed_mps))
        red = self.tc.step(kr, roll_rad)
        ff = self.abs_front.step(kf, fork_extension_m)
        fr = self.abs_rear.step(kr)
        return CrashAvoidanceOutput(kf, kr, red, ff, fr)
