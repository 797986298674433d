"""The state and input layouts of the 11-DOF model: the contract between the multibody core,
the force modules, the truth plant and the observer.

Coordinates (Table 4.3), expressed in the project's ISO 8855 convention (x forward, y left, z up;
see ARCHITECTURE.md). Refined by the multibody owner (issue 4): the derivation (tools/gen_eom.py,
observer/model/generated) is done directly in these ISO axes, so no conversion happens anywhere; the
thesis frames of Table 4.4 map as 1 -> x, 2 -> z, 3 -> -y. Exact definitions:

    q1  front suspension extension, m: distance of the front axle below Q (its position at full
        compression) along the fork slide (positive = fork extended)
    q2  swing-arm angle relative to the main frame, rad: angle of the line pivot P -> rear axle below the
        main frame's x axis (positive = rear axle below the pivot line; increasing q2 = axle moves down,
        the rear suspension extends). The reference pose value follows from the bike file geometry.
    q3  front tyre vertical deflection, m, along the road normal (positive = compressed)
    q4  rear tyre vertical deflection, m, along the road normal (positive = compressed)
    q5  front wheel rotation angle relative to the fork, rad (positive = rolling forward; about +y)
    q6  rear wheel rotation angle relative to the swing-arm, rad (positive = rolling forward)
        (relative to the carrier: what the wheel-speed sensors measure)
    q7  x position of the rear tyre contact point T on the ground plane (frame N), m
    q8  y position of T, m
    q9  roll angle, rad (positive = leaning to the right, rotation about +x of the heading frame;
        the rear-wheel plane's camber)
    q10 yaw angle, rad (positive = counter-clockwise seen from above): heading of the rear wheel
    q11 steer angle, rad (positive = front wheel turned to the left, about the steering axis, up)

Dependent coordinate: the main-frame pitch mu (4.8), positive lifting the front (nose up; note ISO
pitch would be the opposite sign), fixed by the front contact point lying on the road.

Generalised speeds u_r = dq_r/dt (4.10). The thesis's state vector interleaves them:
x = [u1, q1, u2, q2, ..., u11, q11] (4.10, eq. for dx/dt = A x + B u_in + R w).

Input vector u_in, 21 entries (Table 4.9). Meaning at the boundary:

    Tyre forces and moments act on the wheel body at its material point at the contact (S front,
    T rear); the contact frame is x = wheel heading in the road plane (axle x normal), y left in the
    road plane, z = road normal.
    0  Ffwx   front tyre road force on the tyre, contact frame x (wheel heading in the road plane), N
    1  Ffwy   front tyre road force, contact frame y (left in the road plane), N
    2  Ffwz   front tyre road force, contact frame z (road normal, up): the tyre load, N
    3-5       the same for the rear tyre (Frwx, Frwy, Frwz)
    6  Flift  aerodynamic lift at the centre of pressure R, along the road normal (up positive), N
    7  Fdrag  aerodynamic drag at R, magnitude opposing the heading (force = -Fdrag * x_heading, x_heading
              = the yaw-heading axis (cos q10, sin q10, 0)), N
    8  Ffork  front suspension force along the fork slide, extending q1 positive (internal, C on F), N
    9-11      Tmfx, Tmfy, Tmfz: external torques on the main frame A, in A's ISO axes, N m
              (crankshaft inertial/gyroscopic reactions, chain reaction)
    12 Tsay   torque on the swing-arm B about the pivot axis, positive increases q2 (internal, B on A), N m
    13 Tfwx   front tyre overturning moment Mx at the contact, contact frame x, N m
    14 Tfwy   front wheel spin-axis torque from the fork (brake), positive increases u5 (internal), N m
    15 Tfwz   front tyre aligning moment Mz at the contact, contact frame z, N m
    16-18     the same for the rear wheel (Trwx, Trwy: drive + brake from the swing-arm side, Trwz)
    19 Tsteer rider steering torque on the steering assembly F about the steering axis, positive
              steers left (internal, F on A), N m
    20 g      acceleration due to gravity, m/s^2 (an input so that the A/B form stays linear in it)

Non-linear inertial products kept in the Hammerstein form (eqs. 4.34-4.37):
w = [u9^2, u9 u10, u9 u11, u10 u11]. (Refinement, issue 4: the scheduled form in
observer/model/scheduled.py keeps all 45 products of u1..u6, u9, u10, u11 with these four first
(W_PAIRS), because in this model the wheel gyroscopic couples are inertial terms, not inputs, and the
products u5 u9, u5 u10, u5 u11, u6 u9 dominate; N_W stays the size of the thesis's core set.)
"""
from __future__ import annotations

N_DOF = 11
N_STATE = 2 * N_DOF
N_INPUT = 21
N_W = 4

COORDINATE_NAMES: tuple[str, ...] = (
    "fork_extension_m", "swingarm_rad", "tyre_defl_front_m", "tyre_defl_rear_m",
    "wheel_front_rad", "wheel_rear_rad", "x_m", "y_m", "roll_rad", "yaw_rad", "steer_rad",
)

INPUT_NAMES: tuple[str, ...] = (
    "Ffwx", "Ffwy", "Ffwz", "Frwx", "Frwy", "Frwz", "Flift", "Fdrag", "Ffork",
    "Tmfx", "Tmfy", "Tmfz", "Tsay", "Tfwx", "Tfwy", "Tfwz", "Trwx", "Trwy", "Trwz",
    "Tsteer", "g",
)
INPUT_INDEX: dict[str, int] = {name: i for i, name in enumerate(INPUT_NAMES)}

# 0-based indices of q_r (r = 1..11) for readable code: Q[9] is the index of q9 (roll).
Q = {r: r - 1 for r in range(1, N_DOF + 1)}


def x_index_u(r: int) -> int:
    """Index of u_r in the interleaved state x = [u1, q1, ..., u11, q11]."""
    return 2 * (r - 1)


def x_index_q(r: int) -> int:
    """Index of q_r in the interleaved state x."""
    return 2 * (r - 1) + 1


assert len(INPUT_NAMES) == N_INPUT and len(COORDINATE_NAMES) == N_DOF
