"""Prescribed exact motions as TruthSignals, for testing and benchmarking the sensor chain.

NOT a plant: no forces, no dynamics, nothing is simulated; the motions are analytic (a steady turn at
given speed, radius and roll; an upright straight run with a given speed history) and the derived
signals are their exact kinematics. ``motobs simulate`` never uses these.
"""
from __future__ import annotations

import numpy as np

from firmware_sim.drivetrain import load_drivetrain
from firmware_sim.sensors.truth import TruthSignals, specific_force_from_kinematics

G = 9.81


def steady_turn(speed_mps=20.0, radius_m=50.0, turn="right", roll_rad=None, duration_s=4.0, rate_hz=1600.0,
                ref_point=(0.5, 0.0, 0.5), r_roll_front=0.30, r_roll_rear=0.31, gear=3, t0=0.0,
                heading0=0.0, centre=(0.0, 0.0)):
    """A steady turn at constant speed, radius and roll (balanced, tan(roll) = v^2/(g R), if None).
    Returns (truth, info) with the turn centre and yaw rate in info."""
    n = int(round(duration_s * rate_hz)) + 1
    t = t0 + np.arange(n) / rate_hz
    sgn = 1.0 if turn == "left" else -1.0
    kappa = sgn / radius_m
    yaw_rate = speed_mps * kappa
    if roll_rad is None:
        roll_rad = -sgn * np.arctan(speed_mps ** 2 / (G * radius_m))
    yaw = heading0 + yaw_rate * (t - t0)
    cx, cy = centre
    # position on the circle: centre + R * (sin(yaw), -cos(yaw)) rotated for the turn direction
    x = cx + np.sin(yaw) / kappa
    y = cy - np.cos(yaw) / kappa
    acc = np.column_stack([-np.sin(yaw), np.cos(yaw), np.zeros(n)]) * speed_mps * yaw_rate
    roll = np.full(n, roll_rad)
    f = specific_force_from_kinematics(acc, yaw, roll, None, G)
    omega = np.column_stack([np.zeros(n), np.full(n, yaw_rate * np.sin(roll_rad)),
                             np.full(n, yaw_rate * np.cos(roll_rad))])
    dt = load_drivetrain()
    wr = speed_mps / r_roll_rear * (t - t0)
    truth = TruthSignals(
        t_s=t, omega_a_radps=omega, specific_force_ref_a_mps2=f, ref_point_a_m=np.array(ref_point, float),
        wheel_front_rad=speed_mps / r_roll_front * (t - t0), wheel_rear_rad=wr,
        crank_rad=wr * float(dt.overall_ratio(gear)), fork_extension_m=np.full(n, 0.07),
        swingarm_rad=np.full(n, 0.14), steer_rad=np.full(n, -0.01), brake_front_bar=np.zeros(n),
        brake_rear_bar=np.zeros(n), throttle=np.full(n, 0.2), gear=np.full(n, gear), x_m=x, y_m=y,
        yaw_rad=yaw, roll_rad=roll, speed_mps=np.full(n, speed_mps), alpha_a_radps2=np.zeros((n, 3)))
    return truth, {"centre": (cx, cy), "yaw_rate": yaw_rate, "kappa": kappa}


def straight(speed_fn, duration_s=2.0, rate_hz=1600.0, r_roll_front=0.30, r_roll_rear=0.31, gear=2,
             ref_point=(0.5, 0.0, 0.5)):
    """Upright straight-line run along +x with speed(t) given by a callable (exact wheel angles by
    integrating the speed)."""
    n = int(round(duration_s * rate_hz)) + 1
    t = np.arange(n) / rate_hz
    v = np.asarray(speed_fn(t), dtype=float)
    dist = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    a = np.gradient(v, t)
    z = np.zeros(n)
    acc = np.column_stack([a, z, z])
    f = specific_force_from_kinematics(acc, z, z, None, G)
    dt = load_drivetrain()
    wr = dist / r_roll_rear
    return TruthSignals(
        t_s=t, omega_a_radps=np.zeros((n, 3)), specific_force_ref_a_mps2=f, ref_point_a_m=np.array(ref_point, float),
        wheel_front_rad=dist / r_roll_front, wheel_rear_rad=wr, crank_rad=wr * float(dt.overall_ratio(gear)),
        fork_extension_m=np.full(n, 0.08), swingarm_rad=np.full(n, 0.15), steer_rad=z.copy(),
        brake_front_bar=np.zeros(n), brake_rear_bar=np.zeros(n), throttle=np.full(n, 0.3),
        gear=np.full(n, gear), x_m=dist, y_m=z.copy(), yaw_rad=z.copy(), roll_rad=z.copy(), speed_mps=v,
        alpha_a_radps2=np.zeros((n, 3)))
