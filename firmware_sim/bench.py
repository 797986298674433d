"""``motobs bench`` entries of the simulator: sensor-chain throughput, lap planning, the rider's loop.

``simulate_realtime_factor``: simulated seconds per wall second of one whole lap of the default track
with the truth plant (observer/vehicle, RK4 at 1600 Hz), the lap rider and the sensor suite (the
``motobs simulate --scenario lap`` path without writing files), after a short warm-up run that
compiles or loads the numba kernels.
"""
from __future__ import annotations

import numpy as np

from observer.bench import time_call


def run_bench() -> dict[str, float]:
    from firmware_sim.control import RiderObservation
    from firmware_sim.rider import Rider, load_rider_params, plan_speed_profile
    from firmware_sim.sensors import SensorSuite
    from firmware_sim.sensors.kinematic import steady_turn
    from firmware_sim.track import load_track

    track = load_track("nutts_like")
    truth, _ = steady_turn(duration_s=10.0)
    suite = SensorSuite(track.origin, seed=1)
    t_suite = time_call(lambda: suite.measure(truth), min_time_s=0.5, warmup=1)
    params = load_rider_params()
    t_plan = time_call(lambda: plan_speed_profile(track, params), min_time_s=0.5, warmup=1)
    rider = Rider(track, params, seed=1, n_laps=1)
    st = rider.start_state()
    n = 1600
    s = st["speed_mps"] * np.arange(n) / 1600
    x, y = track.position(s)
    yaw = track.heading(s)
    obs = [RiderObservation(k / 1600, float(x[k]), float(y[k]), float(yaw[k]), st["speed_mps"],
                            st["roll_rad"], 0.0, 9000.0) for k in range(n)]

    def one_second():
        r = Rider.__new__(Rider)
        r.__dict__.update(rider.__dict__)      # same plans; fresh loop state below
        r._t_update, r._s_unwrapped = None, None
        for o in obs:
            r.command(o.t_s, o)

    t_rider = time_call(one_second, min_time_s=0.5, warmup=1)
    x0, y0 = track.position(300.0)
    t_proj = time_call(lambda: track.project_near(x0 + 0.3, y0 - 0.2, 300.0), min_time_s=0.2)
    from firmware_sim.plant import make_plant
    from firmware_sim.simulate import run_simulation
    run_simulation(make_plant(track, None), Rider(track, params, seed=1, n_laps=1), track, effects=[], seed=1,
                   scenario="lap", laps=1, max_duration_s=0.05)                     # compile / load kernels
    lap = {}

    def one_lap():
        res = run_simulation(make_plant(track, None), Rider(track, params, seed=1, n_laps=1), track, effects=[],
                             seed=1, scenario="lap", laps=1)
        lap["sim_s"] = float(res.truth.t_s[-1])

    t_lap = time_call(one_lap, min_time_s=0.0, warmup=0)
    from observer.config import config_path
    from observer.vehicle import Vehicle
    veh = Vehicle.from_bike_file(config_path("bikes", "cbr600rr.yaml"))
    info = veh.steady_state(30.0, 0.4)
    drv = veh.driver(drive_mode=1.0, clutch=0.0, rear_torque_cmd_nm=info["drive_torque_nm"],
                     steer_torque_nm=info["steer_torque_nm"])
    t_step = time_call(lambda: [veh.step(drv) for _ in range(160)], min_time_s=0.3, warmup=1) / 160
    return {
        "simulate_realtime_factor": lap["sim_s"] / t_lap,
        "simulate_lap_wall_s": t_lap,
        "vehicle_rk4_step_us": t_step * 1e6,
        "sim_sensor_suite_sim_s_per_wall_s": 10.0 / t_suite,
        "sim_speed_profile_plan_ms": t_plan * 1e3,
        "sim_rider_command_us_per_1600hz_step": t_rider / n * 1e6,
        "sim_track_project_near_us": t_proj * 1e6,
    }
