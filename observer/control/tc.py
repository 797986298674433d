"""Traction control (thesis 4.13.1, Fig. 4.38).

The rear slip ratio (relative to the rear axle's speed, `observer.control.slip`) is compared with a
target looked up from |roll|: the slip below which TC does not intervene. Only positive errors count:

    target   = interp(|roll|, roll_table_rad, slip_target_table)
    error    = max(0, kappa_rear - target)
    T_red    = Ktc * error                      (N m, at the rear wheel)
    T_out    = T_drive - min(T_red, max(T_drive, 0))

so TC never turns drive torque into braking. Ktc is "a constant, which may be found empirically"
(4.13.1); the table and Ktc live in configs/tc_abs.yaml.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from observer.config import ConfigNode


@njit(cache=True)
def tc_slip_target(abs_roll_rad: float, roll_table_rad: np.ndarray, target_table: np.ndarray) -> float:
    """Slip-ratio target at |roll| (linear interpolation, held constant beyond the table)."""
    return np.interp(abs(abs_roll_rad), roll_table_rad, target_table)


@njit(cache=True)
def tc_torque_reduction(slip: float, roll_rad: float, roll_table_rad: np.ndarray,
                        target_table: np.ndarray, ktc_nm: float) -> float:
    """Ktc * max(0, slip - target(|roll|)), N m (>= 0)."""
    err = slip - tc_slip_target(roll_rad, roll_table_rad, target_table)
    if not err > 0.0:                    # also NaN input: no intervention on bad data
        return 0.0
    return ktc_nm * err


@njit(cache=True)
def tc_apply(drive_torque_nm: float, reduction_nm: float) -> float:
    """Drive torque after TC: the reduction removes drive torque but never adds braking."""
    if drive_torque_nm <= 0.0:
        return drive_torque_nm
    return drive_torque_nm - min(reduction_nm, drive_torque_nm)


class TractionControl:
    """Rear-wheel traction control. ``step(slip, roll_rad)`` returns the torque reduction (N m).

    Attributes after a step, for monitoring (4.13: "the extent to which these strategies intervene
    can be monitored"): ``target``, ``error`` (the positive slip error), ``reduction_nm``, ``active``.
    """

    def __init__(self, roll_table_rad, slip_target_table, ktc_nm: float):
        self.roll_table_rad = np.ascontiguousarray(roll_table_rad, dtype=float)
        self.slip_target_table = np.ascontiguousarray(slip_target_table, dtype=float)
        if self.roll_table_rad.ndim != 1 or self.roll_table_rad.shape != self.slip_target_table.shape:
            raise ValueError("TC roll and slip-target tables must be 1-D and of equal length")
        if np.any(np.diff(self.roll_table_rad) <= 0) or self.roll_table_rad[0] < 0:
            raise ValueError("TC roll table must be >= 0 and strictly increasing")
        if ktc_nm < 0:
            raise ValueError(f"Ktc must be >= 0, got {ktc_nm}")
        self.ktc_nm = float(ktc_nm)
        self.reset()

    @classmethod
    def from_config(cls, node: ConfigNode) -> "TractionControl":
        """From the ``traction_control`` node of configs/tc_abs.yaml."""
        roll_deg = node.array("roll_deg", ndim=1, increasing=True)
        target = node.array("slip_target", ndim=1, shape=(len(roll_deg),))
        if roll_deg[0] < 0:
            raise node.error("roll_deg", "angles >= 0 (the table is indexed by |roll|)", list(roll_deg))
        return cls(np.radians(roll_deg), target, node.number("ktc_nm", ge=0))

    def reset(self) -> None:
        self.target = 0.0
        self.error = 0.0
        self.reduction_nm = 0.0
        self.active = False

    def step(self, slip: float, roll_rad: float) -> float:
        self.target = float(tc_slip_target(roll_rad, self.roll_table_rad, self.slip_target_table))
        self.reduction_nm = float(tc_torque_reduction(slip, roll_rad, self.roll_table_rad,
                                                      self.slip_target_table, self.ktc_nm))
        self.error = self.reduction_nm / self.ktc_nm if self.ktc_nm > 0 else max(0.0, slip - self.target)
        self.active = self.error > 0.0
        return self.reduction_nm

    @staticmethod
    def apply(drive_torque_nm: float, reduction_nm: float) -> float:
        return float(tc_apply(drive_torque_nm, reduction_nm))
