"""The observer interface: what the daemon hands a core, and what a core returns.

The daemon (observer/io/daemon.py) assembles one ``Sample`` per 800 Hz logger tick and calls
``core.step(sample)``; the core returns a dict of estimates keyed by ``ESTIMATE_NAMES`` (the same
names as the simulator's truth columns, ISO 8855 signs as ARCHITECTURE.md). Extra keys are allowed
and go to the MCAP log only; a missing required key is logged as NaN and sent as SNA on CAN.

Cores are chosen by name (daemon config ``observer.core``) through ``CORE_FACTORIES``:
``name -> "module:callable"``, imported lazily; the callable is called with the config node of
``observer`` (a ConfigNode, so the core can read its own keys) and returns an ObserverCore.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Mapping, Protocol, runtime_checkable

import numpy as np

#: Estimates every core returns (NaN where it cannot estimate). Units in the names; ISO signs.
ESTIMATE_NAMES: tuple[str, ...] = (
    "speed_mps", "roll_rad", "yaw_rad", "x_m", "y_m", "steer_rad",
    "fx_front_n", "fy_front_n", "fz_front_n", "fx_rear_n", "fy_rear_n", "fz_rear_n",
    "slip_angle_front_rad", "slip_angle_rear_rad", "slip_ratio_front", "slip_ratio_rear",
    "tc_torque_reduction_nm", "abs_front_factor", "abs_rear_factor",
)

# Sample.flags bits (a sample is flagged, never invented: values of non-fresh channels are held).
FLAG_MISSING_FRAME = 1 << 0   # a fast frame of this tick never arrived; its channels are not fresh
FLAG_LATE_FRAME = 1 << 1      # a frame of this tick arrived later than tick.late_after_s
FLAG_TICK_GAP = 1 << 2        # one or more ticks before this one were lost (tick index jumped)
FLAG_OUT_OF_RANGE = 1 << 3    # a decoded value was outside channels.yaml [min, max]: not used, held, not fresh
FLAG_NAMES: dict[int, str] = {FLAG_MISSING_FRAME: "missing_frame", FLAG_LATE_FRAME: "late_frame",
                              FLAG_TICK_GAP: "tick_gap", FLAG_OUT_OF_RANGE: "out_of_range"}


@dataclass(slots=True)
class Sample:
    """One 800 Hz logger tick as the observer sees it.

    t_s:    logger sample time [s] (from the tick frame; the CSV's t_s)
    tick:   tick index since the first tick seen (t_s - t_first) / period, rounded; jumps on lost ticks
    values: float64 array of every channel in configs/channels.yaml order (SI / unit in name).
            A channel that is not fresh holds its last good value (NaN before the first one):
            missing frames and out-of-range values are never used, never interpolated.
    fresh:  bool array, True where the value was received in this tick (slow channels: only on
            the tick their frame arrived)
    flags:  bitfield of FLAG_* above
    index:  channel name -> position in values / fresh
    """

    t_s: float
    tick: int
    values: np.ndarray
    fresh: np.ndarray
    flags: int
    index: Mapping[str, int]

    def __getitem__(self, name: str) -> float:
        return float(self.values[self.index[name]])

    def is_fresh(self, name: str) -> bool:
        return bool(self.fresh[self.index[name]])

    def as_dict(self) -> dict[str, float]:
        return {n: float(self.values[i]) for n, i in self.index.items()}


@runtime_checkable
class ObserverCore(Protocol):
    """An estimator the daemon can drive at 800 Hz."""

    def reset(self) -> None:
        """Forget all state (next step starts from scratch)."""

    def step(self, sample: Sample) -> dict[str, float]:
        """Advance by one tick and return estimates keyed by ESTIMATE_NAMES (extra keys allowed)."""


#: Core factories by name. Add a line for a new core ("module:callable", called with a ConfigNode).
CORE_FACTORIES: dict[str, str] = {
    "kinematic": "observer.baseline:KinematicObserver.from_config",
    "thesis": "observer.estimator.thesis_observer:ThesisObserver.from_config",
}


def make_core(name: str, config=None) -> ObserverCore:
    """Build the core registered under name; config is the daemon's ``observer`` ConfigNode or None."""
    try:
        target = CORE_FACTORIES[name]
    except KeyError:
        raise ValueError(f"unknown observer core {name!r}; known: {', '.join(sorted(CORE_FACTORIES))}") from None
    module_name, _, attr = target.partition(":")
    obj = importlib.import_module(module_name)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj(config)
