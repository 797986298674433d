"""Anti-lock braking (thesis 4.13.2, Fig. 4.39), one instance per wheel.

Only negative slip ratios (under-rotation, relative to the axle speed) are considered:

    error  = kappa - target          (< 0 when the wheel under-rotates more than the target)
    factor = clip(1 + Kabs * error, min_factor, 1)   when error < 0, else 1

Worked example of the thesis (Kabs = 2.0, target -0.05): kappa -0.1 -> 0.9; kappa -0.2 -> 0.7.
The factor multiplies the brake torque applied to the wheel.

Hysteresis ("separate slip targets ... depending on the current slip ratio error"): while inactive
the normal target applies; the step in which kappa passes it activates ABS (that step's factor uses
the normal target), and from then on the error is taken against the stricter target (closer to 0)
until kappa no longer exceeds it; then the normal target is selected again and the factor is 1.

A wheelie also under-rotates the front wheel: the front ABS is disabled (factor 1, state cleared)
while the fork is within `margin` of full extension (q1 >= full_extension - margin).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from observer.config import ConfigNode


@njit(cache=True)
def abs_factor(slip: float, target: float, kabs: float, min_factor: float) -> float:
    """Brake-torque multiplier for one slip and target (no state): clip(1 + Kabs*(slip-target))."""
    err = slip - target
    if not err < 0.0:                    # also NaN input: never modulate on bad data
        return 1.0
    f = 1.0 + kabs * err
    if f < min_factor:
        return min_factor
    return f


@njit(cache=True)
def abs_step(slip: float, extension_m: float, active: bool, normal_target: float,
             strict_target: float, kabs: float, min_factor: float, disable_extension_m: float):
    """One ABS step. Returns (factor, active_after).

    extension_m >= disable_extension_m disables the strategy (wheelie); pass +inf to never disable.
    """
    if extension_m >= disable_extension_m:
        return 1.0, False
    if active:
        if slip >= strict_target:        # recovered past the stricter target: back to normal
            return 1.0, False
        return abs_factor(slip, strict_target, kabs, min_factor), True
    if slip < normal_target:             # passes the normal target: activate
        return abs_factor(slip, normal_target, kabs, min_factor), True
    return 1.0, False


class AntiLockBrake:
    """ABS for one wheel. ``step(slip, extension_m=-inf)`` returns the brake-torque factor in [min, 1].

    ``extension_m`` is the suspension extension that signals the wheel leaving the ground: the fork
    extension q1 for the front wheel (m, from fully compressed). Attributes after a step: ``factor``,
    ``active`` (stricter target selected), ``disabled`` (wheelie gate), ``target`` (the one in use).
    """

    def __init__(self, slip_target: float, strict_slip_target: float, kabs: float,
                 min_factor: float = 0.0, disable_extension_m: float = np.inf):
        if not slip_target < 0:
            raise ValueError(f"ABS slip target must be < 0, got {slip_target}")
        if not slip_target <= strict_slip_target < 0:
            raise ValueError(f"ABS strict target must lie in [target, 0): target {slip_target}, "
                             f"strict {strict_slip_target}")
        if kabs <= 0 or not 0 <= min_factor < 1:
            raise ValueError(f"ABS needs Kabs > 0 and 0 <= min_factor < 1, got {kabs}, {min_factor}")
        self.slip_target = float(slip_target)
        self.strict_slip_target = float(strict_slip_target)
        self.kabs = float(kabs)
        self.min_factor = float(min_factor)
        self.disable_extension_m = float(disable_extension_m)
        self.reset()

    @classmethod
    def from_config(cls, node: ConfigNode, kabs: float, min_factor: float) -> "AntiLockBrake":
        """From a wheel node (``abs.front`` / ``abs.rear``) of configs/tc_abs.yaml."""
        target = node.number("slip_target", lt=0)
        strict = node.number("strict_slip_target", lt=0, ge=target)
        disable = np.inf
        if "wheel_lift_disable" in node:
            gate = node.child("wheel_lift_disable")
            full = gate.number("full_extension_m", gt=0)
            disable = full - gate.number("margin_m", ge=0, lt=full)
        return cls(target, strict, node.number("kabs", kabs, gt=0), min_factor, disable)

    def reset(self) -> None:
        self.active = False
        self.disabled = False
        self.factor = 1.0
        self.target = self.slip_target

    def step(self, slip: float, extension_m: float = -np.inf) -> float:
        self.disabled = extension_m >= self.disable_extension_m
        self.target = self.strict_slip_target if self.active else self.slip_target
        f, self.active = abs_step(slip, extension_m, self.active, self.slip_target,
                                  self.strict_slip_target, self.kabs, self.min_factor,
                                  self.disable_extension_m)
        self.factor = float(f)
        return self.factor
