"""Crash avoidance (thesis 4.13): traction control and anti-lock braking from the observer's slip
estimates. Scalar numba cores for the 800 Hz loop, thin stateful classes around them."""
from observer.control.slip import slip_ratio
from observer.control.tc import TractionControl, tc_slip_target, tc_torque_reduction
from observer.control.abs import AntiLockBrake, abs_factor, abs_step

__all__ = ["slip_ratio", "TractionControl", "tc_slip_target", "tc_torque_reduction",
           "AntiLockBrake", "abs_factor", "abs_step"]
