"""The rider's controllers, shared by the lap rider and the test scenarios (thesis 4.12, 7.4).

Signs: ISO 8855 (ARCHITECTURE.md). Roll positive = lean right; steering torque positive steers left.
To lean further right the rider first steers left (counter-steer, 7.4.2), so steering torque has the
sign of the roll error: T = Kp e + Ki int(e) - Kd roll_rate (derivative on the measurement, so a
set-point change does not kick).

    RollController    set-point shaping of 7.4.2 (rate limit 1.2 rad/s, low pass tau 0.15 s), then PID
    SpeedController   PI on speed plus feed-forward (m a_plan + drag) r -> rear wheel torque demand (4.12)
    Actuator          wheel torque demand -> throttle (rider's engine estimate) or brake pressures
    Shifter           gear changes: throttle cut on up-shifts; clutch + blip on down-shifts
All gains and timings come from configs/rider.yaml (section ``controller`` and ``shifting``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DriverCommand:
    """What the rider does to the bike at one instant (the plant's input side)."""

    throttle: float            # 0..1 throttle opening (the potentiometer reads this, 6.6.2)
    brake_front_bar: float     # front master-cylinder pressure
    brake_rear_bar: float
    gear: int                  # 0 = neutral, 1..6
    clutch: float              # lever pull: 0 = released (engaged) .. 1 = pulled (disengaged)
    steer_torque_nm: float     # about the steering axis, positive steers left (u_in[19], Table 4.9)


@dataclass(frozen=True)
class RiderObservation:
    """What the rider perceives of the plant; the plant fills this at each step."""

    t_s: float
    x_m: float                 # ground position, track ENU frame
    y_m: float
    yaw_rad: float             # heading of the bike, CCW from east
    speed_mps: float
    roll_rad: float
    roll_rate_radps: float
    rpm: float


class RateLimitedLowPass:
    """Set-point shaping of 7.4.2: slew-rate limit, then a first-order low pass discretised exactly:
    y += (1 - exp(-dt / tau)) (x_limited - y)."""

    def __init__(self, rate_limit: float, tau_s: float, y0: float = 0.0):
        self.rate = rate_limit
        self.tau = tau_s
        self.limited = y0
        self.y = y0

    def reset(self, y0: float) -> None:
        self.limited = y0
        self.y = y0

    def step(self, x: float, dt: float) -> float:
        d = min(max(x - self.limited, -self.rate * dt), self.rate * dt)
        self.limited += d
        self.y += (1.0 - np.exp(-dt / self.tau)) * (self.limited - self.y)
        return self.y


class RollController:
    def __init__(self, c: dict, roll0: float = 0.0):
        self.shaper = RateLimitedLowPass(c["roll_rate_limit_radps"], c["roll_filter_tau_s"], roll0)
        self.kp, self.ki, self.kd = c["roll_kp_nm_per_rad"], c["roll_ki_nm_per_rad_s"], c["roll_kd_nm_per_radps"]
        self.limit = c["steer_torque_limit_nm"]
        self.integral = 0.0
        self.set_point = roll0

    def step(self, roll_ref: float, roll: float, roll_rate: float, dt: float) -> float:
        self.set_point = self.shaper.step(roll_ref, dt) if dt > 0 else self.shaper.y
        err = self.set_point - roll
        torque = self.kp * err + self.ki * (self.integral + err * dt) - self.kd * roll_rate
        if abs(torque) < self.limit:          # conditional integration: no wind-up at the limit
            self.integral += err * dt
        return float(min(max(torque, -self.limit), self.limit))


class SpeedController:
    def __init__(self, c: dict, mass_kg: float, radius_m: float, drag_n):
        self.kp, self.ki = c["speed_kp_nm_per_mps"], c["speed_ki_nm_per_m"]
        self.m, self.r = mass_kg, radius_m
        self.drag_n = drag_n
        self.integral = 0.0

    def step(self, v_ref: float, a_ff: float, v: float, dt: float) -> float:
        """Rear-wheel torque demand, N m (negative: braking)."""
        err = v_ref - v
        self.integral += err * dt
        return (a_ff * self.m + float(self.drag_n(v))) * self.r + self.kp * err + self.ki * self.integral


class Actuator:
    """Torque demand -> (throttle, front bar, rear bar) through the rider's estimates."""

    def __init__(self, c: dict, drivetrain, rpm_tab, torque_tab, efficiency: float):
        self.dt = drivetrain
        self.rpm_tab, self.tq_tab = rpm_tab, torque_tab
        self.eta = efficiency
        self.kf, self.kr = c["brake_front_nm_per_bar"], c["brake_rear_nm_per_bar"]
        self.share = c["brake_front_share"]

    def __call__(self, torque_nm: float, rpm: float, gear: int) -> tuple[float, float, float]:
        if torque_nm >= 0.0:
            ratio = float(self.dt.overall_ratio(gear)) * self.eta
            wot = float(np.interp(max(rpm, self.rpm_tab[0]), self.rpm_tab, self.tq_tab))
            return float(min(max(torque_nm / max(ratio * wot, 1e-6), 0.0), 1.0)), 0.0, 0.0
        brake = -torque_nm
        return (0.0, float(min(self.share * brake / self.kf, 100.0)),
                float(min((1.0 - self.share) * brake / self.kr, 100.0)))


class Shifter:
    """Gear state machine. ``request(t, rpm, lower_gear_rpm, braking)`` may start a shift;
    ``overlay(t, throttle)`` returns (throttle, clutch, gear) with the shift's throttle and clutch."""

    def __init__(self, sh: dict, n_gears: int, gear0: int, min_gear: int = 1):
        self.sh = sh
        self.n = n_gears
        self.min_gear = min_gear
        self.gear = gear0
        self.kind = ""
        self.t_start = -1e9
        self.t_last = -1e9
        self.changed = False

    def request(self, t: float, rpm: float, lower_gear_rpm: float, braking: bool) -> None:
        if self.kind or t - self.t_last < self.sh["min_time_between_shifts_s"]:
            return
        if self.gear < self.n and rpm >= self.sh["upshift_rpm"]:
            self.kind = "up"
        elif (self.gear > self.min_gear and braking and lower_gear_rpm < self.sh["downshift_target_rpm"]):
            self.kind = "down"
        else:
            return
        self.t_start = self.t_last = t
        self.changed = False

    def overlay(self, t: float, throttle: float) -> tuple[float, float, int]:
        clutch = 0.0
        tau = t - self.t_start
        if self.kind == "up":
            cut = self.sh["upshift_cut_s"]
            if tau < cut:
                throttle = 0.0                           # the torque cut of an up-shift (7.3.2)
                if tau >= 0.5 * cut and not self.changed:
                    self.gear, self.changed = self.gear + 1, True
            else:
                self.kind = ""
        elif self.kind == "down":
            total = self.sh["downshift_clutch_s"]
            if tau < total:
                clutch = 1.0 if tau < 0.6 * total else max(0.0, 1.0 - (tau - 0.6 * total) / (0.4 * total))
                if 0.04 <= tau < 0.04 + self.sh["downshift_blip_s"]:
                    throttle = max(throttle, self.sh["downshift_blip_pct"] / 100.0)   # the blip
                if tau >= 0.08 and not self.changed:
                    self.gear, self.changed = self.gear - 1, True
            else:
                self.kind = ""
        return throttle, clutch, self.gear
