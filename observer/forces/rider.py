"""Rider body position: lateral offset of the main frame's mass centre from the accelerometers (4.6).

Fig. 4.15: in a steady turn the resultant of gravity and centripetal acceleration passes through the
combined mass centre and the wheelbase line W. In main-frame axes it makes an angle theta with the bike's
centre plane, tan(theta) = a_y / a_z, so the combined mass centre sits at (eq. 4.8)

    Y = T_y + Z a_y / a_z

(T_y: lateral offset of the wheelbase line from the centre plane due to the tyre profiles; Z: height of
the combined mass centre above the wheelbase line, frame D). Only body A (frame + rider) is offset
(eqs. 4.9-4.10: Y = M_A A_y / M_M), so (eq. 4.11)

    A_y = (M_M / M_A) (T_y + Z a_y / a_z)

Axes: ISO (y left, z up) throughout; a_y, a_z are the specific forces an IMU on A reads (a_z ~ +g at
rest). The form of eq. 4.11 is the same in the thesis's axes (3 = right): a rider hanging off to the
inside of a right-hand turn gives a_y < 0 and A_y < 0 here (positive to the right in the thesis).

Surrogate channels (4.6, "Plan B" when the IMU accelerations were unusable):

    a'_y = 1.9 q9           (thesis axes, m/s^2 per rad of roll; ISO: a'_y = -1.9 q9, since the rider
                             moves to the inside, i.e. to the right for q9 > 0)
    a_c = v omega,  phi = atan(a_c / g),  a_r = g / cos(phi),  a'_z = sqrt(a_r^2 - a'_y^2)

The offset enters the model as a roll torque on A (``rider_roll_torque_nm``): the moment of A's weight
and inertial force in the accelerating frame about A's x axis, -M_A A_y f_z, with f_z the specific force
along A's z (a_r of the surrogate construction in a steady turn). This is the quasi-static effect of
moving A's mass centre sideways; the change of A's inertia products with A_y is neglected.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from observer.config import ConfigNode


@dataclass(frozen=True)
class RiderParams:
    surrogate_ay_gain_mps2_per_rad: float   # thesis axes (1.9)
    max_offset_m: float               # physical limit of hanging off (clip for the estimate)

    @classmethod
    def from_config(cls, node: ConfigNode) -> "RiderParams":
        return cls(node.number("surrogate_ay_gain_mps2_per_rad", ge=0.0), node.number("max_offset_m", gt=0))


@njit(cache=True)
def frame_com_lateral_offset_m(ay, az, t_y, z_height, m_total, m_frame):
    """Eq. 4.11: A_y (m, ISO + left) from the IMU's a_y, a_z (m/s^2), the tyre-profile offset T_y (m),
    the combined mass-centre height above the wheelbase line Z (m) and masses M_M, M_A (kg)."""
    return (m_total / m_frame) * (t_y + z_height * ay / az)


AZ_MIN_FRACTION_OF_G = 0.25   # below g/4 the specific force a_z carries no lean information (airborne)


@njit(cache=True)
def frame_com_offset_estimate_m(ay, az, t_y, z_height, m_total, m_frame, max_offset, g):
    """Eq. 4.11 clipped to the hanging-off limit; a_z below g/4 (airborne, cresting) gives 0 (no
    information, 4.6: a_z should not stay below g). g: the bike file's gravity (m/s^2)."""
    if az < AZ_MIN_FRACTION_OF_G * g:
        return 0.0
    a = frame_com_lateral_offset_m(ay, az, t_y, z_height, m_total, m_frame)
    return min(max(a, -max_offset), max_offset)


@njit(cache=True)
def surrogate_accelerations(roll_rad, speed_mps, yaw_rate_radps, gain, g):
    """(a'_y, a'_z) in ISO axes (m/s^2) from roll, road speed and yaw rate (4.6 surrogate channels)."""
    ay = -gain * roll_rad
    ac = speed_mps * yaw_rate_radps
    phi = math.atan(ac / g)
    ar = g / math.cos(phi)
    rad = ar * ar - ay * ay
    az = math.sqrt(rad) if rad > 0.0 else 0.0
    return ay, az


@njit(cache=True)
def rider_roll_torque_nm(offset_m, m_frame, f_z):
    """Roll torque (about A's x, N m) of A's mass centre moved sideways by offset_m (ISO + left),
    for specific force f_z along A's z (m/s^2): -M_A A_y f_z."""
    return -m_frame * offset_m * f_z
