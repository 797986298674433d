"""The simulation loop's bookkeeping, driven by a replay test double (NOT a plant: it replays a
prescribed kinematic steady turn and ignores the rider's commands, which it only records)."""
import numpy as np
import pytest

from firmware_sim.control import RiderObservation
from firmware_sim.effects import parse_effects
from firmware_sim.outputs import TRUTH_COLUMNS
from firmware_sim.scenarios import ScenarioRider
from firmware_sim.sensors.kinematic import steady_turn
from firmware_sim.simulate import run_simulation, stack_truth
from firmware_sim.track import load_track
from observer.io.csvlog import read_log


class ReplayDouble:
    rate_hz = 1600.0

    def __init__(self, duration_s):
        self.trace, _ = steady_turn(speed_mps=20.0, radius_m=50.0, duration_s=duration_s)
        self.ref_point_a_m = self.trace.ref_point_a_m
        self.i = 0
        self.commands = []

    def reset(self, start, mods, track):
        self.start, self.mods, self.track = start, mods, track
        self.i = 0

    def observation(self):
        tr, i = self.trace, self.i
        return RiderObservation(tr.t_s[i], tr.x_m[i], tr.y_m[i], tr.yaw_rad[i], tr.speed_mps[i], tr.roll_rad[i],
                                0.0, 9000.0)

    def truth_sample(self):
        tr, i = self.trace, self.i
        s = {name: getattr(tr, name)[i] for name in ("omega_a_radps", "specific_force_ref_a_mps2",
             "wheel_front_rad", "wheel_rear_rad", "crank_rad", "fork_extension_m", "swingarm_rad", "steer_rad",
             "brake_front_bar", "brake_rear_bar", "throttle", "gear", "x_m", "y_m", "yaw_rad", "roll_rad",
             "speed_mps")}
        for c in TRUTH_COLUMNS:
            s.setdefault(c, 0.0)
        del s["t_s"], s["lap"]
        s["yaw_rate_radps"] = tr.omega_a_radps[i, 2]          # an extra truth column
        return s

    def step(self, cmd):
        self.commands.append(cmd)
        self.i += 1


def test_runner_bookkeeping(tmp_path):
    track = load_track("nutts_like")
    plant = ReplayDouble(duration_s=3.0)
    rider = ScenarioRider("steady_turn")
    effects = parse_effects(["aero_drag:scale=1.2", "gyro_bias:axis=x,radps=0.05"])
    res = run_simulation(plant, rider, track, effects=effects, seed=3, scenario="steady_turn",
                         max_duration_s=2.0, out_csv=tmp_path / "run.csv")
    assert plant.mods.cda_scale == 1.2                      # plant-side effect handed to the plant
    assert plant.start["speed_mps"] == 20.0
    n = len(res.measured["t_s"])
    assert n == 1601 and len(res.truth.t_s) == 3202        # 0..2 s at 1600 Hz, ending on a whole 800 Hz tick
    np.testing.assert_array_equal(res.truth_columns["t_s"], res.measured["t_s"])
    log = read_log(res.paths["measured"])
    assert np.mean(log["wx_radps"]) == pytest.approx(0.05, abs=1e-3)   # sensor-side effect in the chain
    header = res.paths["truth"].read_text().splitlines()[0].split(",")
    assert header[:len(TRUTH_COLUMNS)] == list(TRUTH_COLUMNS) and header[-1] == "yaw_rate_radps"
    assert len(plant.commands) == len(res.truth.t_s) - 1
    assert {c.gear for c in plant.commands} == {rider.gear} and all(c.clutch == 0.0 for c in plant.commands)
    assert np.all(res.truth_columns["lap"] == 0)


def test_stack_truth_names_a_missing_field():
    plant = ReplayDouble(duration_s=0.01)
    samples = []
    for _ in range(10):
        samples.append(plant.truth_sample())
        plant.step(None)
    del samples[4]["crank_rad"]
    with pytest.raises(ValueError, match="truth sample 4 .* lacks field 'crank_rad'"):
        stack_truth(np.arange(10) / 1600, samples, plant.ref_point_a_m)
