"""Test scenarios other than a lap (motobs simulate --scenario ...): the rider's set-points for the
thesis's model tests and coast-downs. Same controllers as the lap rider (firmware_sim.control).

    straight             upright at constant speed along the x axis of the track frame (east)
    steady_turn          constant speed and roll (7.4.1: 45 deg), the radius is what the bike makes of it
    roll_step            roll set-point step 0 -> 50 deg at 20 m/s through the 7.4.2 shaping
    coastdown_freewheel  clutch pulled, throttle closed, upright, from ~51 m/s down to 8 m/s (6.7)
    coastdown_4th        4th gear, clutch engaged, throttle closed, 14,000 -> 3,000 rpm (6.7)

Roll is positive to the right (ISO); the steady turn and the step are right-hand turns. Speed is held
by the PI on rear-wheel torque in the first three (7.4: low gains); the coast-downs are open loop.
``finished(obs)`` tells the plant when the scenario is over.
"""
from __future__ import annotations

import numpy as np

from firmware_sim.control import (Actuator, DriverCommand, RiderObservation, RollController, SpeedController,
                                  path_curvature_correction)
from firmware_sim.rider import GRAVITY_MPS2, LimitModel, RiderParams, load_rider_params, roll_target_rad

SCENARIO_NAMES = ("straight", "steady_turn", "roll_step", "coastdown_freewheel", "coastdown_4th")


class ScenarioRider:
    def __init__(self, name: str, params: RiderParams | None = None, g: float = GRAVITY_MPS2):
        if name not in SCENARIO_NAMES:
            raise ValueError(f"unknown scenario '{name}' (scenarios: lap, {', '.join(SCENARIO_NAMES)})")
        self.name = name
        self.params = params or load_rider_params()
        self.g = g
        sc = self.params.node.child("scenarios")
        self.cfg = sc.child(name)
        self.cruise_rpm = sc.number("cruise_rpm", gt=0)
        c = self.params.node.child("controller")
        self.c = {k: c.number(k) for k in c.keys()}
        self.lim = LimitModel(self.params, g=g)
        self.dt = self.params.drivetrain
        self.duration = self.cfg.number("duration_s", gt=0)
        self.roll = RollController(self.c, 0.0)
        self.speed = SpeedController(self.c, self.lim.mass, self.lim.r_rear, self.lim.drag_n)
        self.actuate = Actuator(self.c, self.dt, self.lim.rpm_tab, self.lim.tq_tab, self.lim.eta,
                                self.params.closed_throttle, self.params.part_throttle)
        self._period = 1.0 / self.c["update_rate_hz"]
        self._t_update: float | None = None
        self._held = DriverCommand(0.0, 0.0, 0.0, self.gear, self.clutch, 0.0)

    # -- what the scenario is -----------------------------------------------------------------
    @property
    def v0(self) -> float:
        if self.name == "coastdown_4th":
            omega = self.cfg.number("start_rpm", gt=0) * 2 * np.pi / 60 / float(self.dt.overall_ratio(self.gear))
            return omega * self.lim.r_rear
        if self.name == "coastdown_freewheel":
            return self.cfg.number("start_speed_mps", gt=0)
        return self.cfg.number("speed_mps", gt=0)

    @property
    def gear(self) -> int:
        if self.name == "coastdown_4th":
            return self.cfg.integer("gear", ge=1, le=self.dt.n_gears)
        v = self.cfg.number("start_speed_mps" if self.name == "coastdown_freewheel" else "speed_mps", gt=0)
        rpm = [float(self.dt.rpm_from_wheel(v / self.lim.r_rear, g)) for g in range(1, self.dt.n_gears + 1)]
        return int(np.argmin(np.abs(np.array(rpm) - self.cruise_rpm))) + 1

    @property
    def clutch(self) -> float:
        return 1.0 if self.name == "coastdown_freewheel" else 0.0

    def roll_set_point(self, t: float) -> float | None:
        """Roll target (rad) at time t, or None when the rider holds a straight line instead."""
        if self.name == "steady_turn":
            return float(np.radians(self.cfg.number("roll_deg", gt=-70, lt=70)))
        if self.name == "roll_step":
            a = np.radians(self.cfg.number("roll_from_deg"))
            b = np.radians(self.cfg.number("roll_to_deg"))
            return float(b if t >= self.cfg.number("step_time_s", ge=0) else a)
        return None

    def start_state(self) -> dict:
        roll0 = 0.0
        if self.name == "roll_step":
            roll0 = float(np.radians(self.cfg.number("roll_from_deg")))
        return {"x_m": 0.0, "y_m": 0.0, "yaw_rad": 0.0, "speed_mps": self.v0, "roll_rad": roll0,
                "gear": self.gear, "clutch": self.clutch}

    def finished(self, obs: RiderObservation) -> bool:
        if obs.t_s >= self.duration:
            return True
        if self.name == "coastdown_freewheel":
            return obs.speed_mps <= self.cfg.number("end_speed_mps", gt=0)
        if self.name == "coastdown_4th":
            return obs.rpm <= self.cfg.number("end_rpm", gt=0)
        return False

    # -- closed loop --------------------------------------------------------------------------
    def command(self, t: float, obs: RiderObservation) -> DriverCommand:
        if self._t_update is None or t - self._t_update >= self._period - 1e-12:
            dt = 0.0 if self._t_update is None else t - self._t_update
            if self._t_update is None:
                self.roll.shaper.reset(obs.roll_rad)
            self._t_update = t
            self._held = self._update(t, dt, obs)
        return self._held

    def _update(self, t: float, dt: float, obs: RiderObservation) -> DriverCommand:
        target = self.roll_set_point(t)
        if target is None:    # hold the line y = 0 heading east: path tracking as in the lap rider
            e_psi = (obs.yaw_rad + np.pi) % (2 * np.pi) - np.pi
            kappa = path_curvature_correction(obs.y_m, e_psi, obs.speed_mps, self.c)
            target = float(roll_target_rad(obs.speed_mps, kappa, g=self.g))
        torque = self.roll.step(target, obs.roll_rad, obs.roll_rate_radps, dt, obs.speed_mps)
        if self.name.startswith("coastdown"):
            return DriverCommand(0.0, 0.0, 0.0, self.gear, self.clutch, torque)
        t_wheel = self.speed.step(self.v0, 0.0, obs.speed_mps, dt)
        throttle, bf, br = self.actuate(t_wheel, obs.rpm, self.gear)
        return DriverCommand(throttle, bf, br, self.gear, 0.0, torque)
