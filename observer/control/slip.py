"""Longitudinal slip ratio relative to the axle's speed (thesis 4.13.1, Figs. 4.38-4.39).

    kappa = (omega * R_roll - V_axle) / |V_axle|

omega is the wheel's spin rate (rad/s, positive rolling forward), R_roll the effective rolling radius
at the current camber (tyre profile, 5.5) in m, V_axle the axle's speed along the wheel heading in
the road plane (m/s): M v^D_1 for the rear axle D, H v^G_1 for the front axle G. The slip is a ratio
against the axle speed, never a ratio of the two wheel speeds. kappa > 0 wheel over-rotating (drive),
kappa < 0 under-rotating (braking); this is the MF ISO-W kappa up to the small difference between
rolling radius and effective radius.

Below min_speed_mps the ratio is not defined (and wheel-speed pulses are too sparse to trust it),
so 0 is returned: TC and ABS then do not act.
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def slip_ratio(wheel_radps: float, rolling_radius_m: float, axle_speed_mps: float,
               min_speed_mps: float) -> float:
    """kappa = (omega R - V) / |V|; 0 when |V| < min_speed_mps."""
    v = abs(axle_speed_mps)
    if v < min_speed_mps:
        return 0.0
    return (wheel_radps * rolling_radius_m - axle_speed_mps) / v


@njit(cache=True)
def rolling_radius_m(profile_coeffs, camber_rad: float, deflection_m: float) -> float:
    """Rolling radius from the tyre profile (5.5): distance from the spin axis to the loaded contact
    point, z(gamma) - d cos(gamma). ``profile_coeffs`` = observer.tyre.profile.TyreProfile.to_vector();
    camber in ISO-W (observer/tyre/conventions.py); d the tyre's vertical deflection (q3 or q4), m.
    This is 4.13's "converted to road speed, using the roll angle and tyre profile data"."""
    c1, c2, c3, c4 = profile_coeffs[7], profile_coeffs[8], profile_coeffs[9], profile_coeffs[10]
    g2 = camber_rad * camber_rad
    z = ((c1 * g2 + c2) * g2 + c3) * g2 + c4
    return z - deflection_m * math.cos(camber_rad)
