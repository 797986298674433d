"""The truth plant (firmware_sim/plant.py): the Plant protocol on the full vehicle, and every plant-side
effect acting where its physics acts (observer/vehicle/vehicle.py)."""
import math

import numpy as np
import pytest

from firmware_sim.effects import PlantModifications, parse_effects, plant_modifications
from firmware_sim.plant import make_plant
from firmware_sim.scenarios import ScenarioRider
from firmware_sim.simulate import _TRUTH_FIELDS, run_simulation
from firmware_sim.track import load_track
from observer.config import config_path
from observer.vehicle import Vehicle
from observer.vehicle import kernel as kn

BIKE = config_path("bikes", "cbr600rr.yaml")


@pytest.fixture(scope="module")
def track():
    return load_track("nutts_like")


@pytest.fixture(scope="module")
def nominal():
    return Vehicle.from_bike_file(BIKE)


def _mods(*effects):
    return plant_modifications(parse_effects(list(effects)), 0.0)


def _steady(veh, v=20.0, roll=0.0):
    info = veh.steady_state(v, roll)
    return info, veh.outputs()


def test_straight_scenario_holds_speed_and_line(track, tmp_path):
    plant = make_plant(track, None)
    res = run_simulation(plant, ScenarioRider("straight"), track, effects=[], seed=1, scenario="straight",
                         max_duration_s=3.0, out_csv=tmp_path / "s.csv")
    c = res.truth_columns
    assert np.all(np.abs(c["speed_mps"] - 20.0) < 0.3)
    assert np.max(np.abs(c["roll_rad"])) < 0.01 and np.max(np.abs(c["y_m"])) < 0.05
    assert c["x_m"][-1] == pytest.approx(60.0, abs=1.0)
    # loads carry the weight; the rear drives against the drag
    assert np.mean(c["fz_front_n"] + c["fz_rear_n"]) == pytest.approx(270.0 * 9.81, rel=0.01)
    assert np.mean(c["fx_rear_n"]) > 50.0
    # the IMU reads gravity up
    assert np.mean(res.truth.specific_force_ref_a_mps2[:, 2]) == pytest.approx(9.81, abs=0.05)
    for p in res.paths.values():
        assert p.exists()


def test_truth_sample_has_every_sensor_field(track):
    plant = make_plant(track, None)
    rider = ScenarioRider("straight")
    plant.reset(rider.start_state(), plant.mods, track)
    s = plant.truth_sample()
    missing = [f for f in _TRUTH_FIELDS if f not in s and f not in ("output_shaft_rad",)]
    assert not missing
    assert plant.observation().rpm > 1000.0


def test_same_seed_same_files(track, tmp_path):
    out = []
    for k in range(2):
        plant = make_plant(track, None)
        res = run_simulation(plant, ScenarioRider("roll_step"), track, effects=parse_effects(["gyro_bias"]), seed=4,
                             scenario="roll_step", max_duration_s=0.5, out_csv=tmp_path / f"r{k}.csv")
        out.append(res.paths)
    for kind in ("measured", "truth"):
        assert out[0][kind].read_bytes() == out[1][kind].read_bytes()


def test_rolling_radius_changes_wheel_spin(nominal):
    veh = Vehicle.from_bike_file(BIKE, _mods("wheel_radius_error:wheel=rear,scale=0.97"))
    _, o0 = _steady(nominal)
    _, o1 = _steady(veh)
    # the smaller tyre spins faster for the same road speed: more pulses per metre
    assert o1["wheel_rear_radps"] / o0["wheel_rear_radps"] == pytest.approx(1 / 0.97, rel=2e-3)
    assert o1["wheel_front_radps"] == pytest.approx(o0["wheel_front_radps"], rel=1e-4)


def test_tyre_lateral_grip_scales_cornering_stiffness(nominal):
    veh = Vehicle.from_bike_file(BIKE, _mods("tyre_lateral_grip:wheel=rear,scale=0.8"))
    _, o0 = _steady(nominal, 20.0, 0.4)
    _, o1 = _steady(veh, 20.0, 0.4)
    a0, a1 = o0["slip_angle_rear_lagged_rad"], o1["slip_angle_rear_lagged_rad"]
    assert a1 / a0 > 1.1                       # less stiffness: more slip for the turn's side force
    # the front's slip (near zero here: its camber force carries the turn) moves far less than the rear's
    df = o1["slip_angle_front_lagged_rad"] - o0["slip_angle_front_lagged_rad"]
    assert abs(df) < 0.2 * abs(a1 - a0)


def test_added_mass_loads_the_tyres(nominal):
    veh = Vehicle.from_bike_file(BIKE, _mods("mass_offset:kg=20,x_m=0.4,y_m=0,z_m=0.8"))
    _, o0 = _steady(nominal)
    _, o1 = _steady(veh)
    dfz = (o1["fz_front_n"] + o1["fz_rear_n"]) - (o0["fz_front_n"] + o0["fz_rear_n"])
    assert dfz == pytest.approx(20 * 9.81, rel=0.02)
    assert o1["fz_rear_n"] - o0["fz_rear_n"] > o1["fz_front_n"] - o0["fz_front_n"]   # placed behind the CoM
    assert veh.mass[0] == pytest.approx(nominal.mass[0] + 20.0)


def test_rider_lean_tightens_the_turn(nominal):
    veh = Vehicle.from_bike_file(BIKE, _mods("rider_lean:m_per_rad=0.1"))
    i0, _ = _steady(nominal, 20.0, 0.5)
    i1, _ = _steady(veh, 20.0, 0.5)
    # A's mass centre to the inside: the same roll balances more lateral acceleration
    assert abs(i1["yaw_rate_radps"]) > abs(i0["yaw_rate_radps"]) * 1.02


def test_aero_drag_and_headwind(nominal):
    i0, o0 = _steady(nominal, 20.0)
    i1, o1 = _steady(Vehicle.from_bike_file(BIKE, _mods("aero_drag:scale=1.5")), 20.0)
    assert o1["drag_n"] == pytest.approx(1.5 * o0["drag_n"], rel=1e-6)
    assert i1["drive_torque_nm"] > i0["drive_torque_nm"]
    wind = PlantModifications(wind_enu_mps=(-5.0, 0.0))          # blowing against a bike heading east
    _, o2 = _steady(Vehicle.from_bike_file(BIKE, wind), 20.0)
    _, o3 = _steady(nominal, 25.0)
    assert o2["drag_n"] == pytest.approx(o3["drag_n"], rel=1e-6)


def test_brake_gain_scales_brake_torque(nominal):
    veh = Vehicle.from_bike_file(BIKE, _mods("brake_gain:wheel=front,scale=0.8"))
    out = []
    for v in (nominal, veh):
        v.steady_state(20.0, 0.0)
        drv = v.driver(brake_front_bar=10.0, gear=3.0)
        aux = np.empty(kn.N_AUX)
        v._prepare(drv)
        kn.vehicle_derivative(v.x, drv, v.mp, np.empty(kn.N_X), aux)
        v0 = v.driver(gear=3.0)
        aux0 = np.empty(kn.N_AUX)
        kn.vehicle_derivative(v.x, v0, v.mp, np.empty(kn.N_X), aux0)
        out.append(aux[kn.A_UIN + 14] - aux0[kn.A_UIN + 14])
    assert out[1] / out[0] == pytest.approx(0.8, rel=1e-9)
    assert out[0] == pytest.approx(-37.0 * 10.0, rel=1e-6)


def test_road_grade_gravity_and_accelerometer(nominal):
    i0, o0 = _steady(nominal, 20.0)
    veh = Vehicle.from_bike_file(BIKE)
    veh.set_road(math.atan(0.05), 0.0)
    i1, o1 = _steady(veh, 20.0)
    veh.set_road(math.atan(0.05), 0.0)
    o1 = veh.outputs()
    # uphill: the rear pushes the extra m g sin(theta) along the road
    extra = o1["fx_rear_n"] + o1["fx_front_n"] - o0["fx_rear_n"] - o0["fx_front_n"]
    assert extra == pytest.approx(270 * 9.81 * math.sin(math.atan(0.05)), rel=0.03)
    # at constant speed the accelerometer feels gravity only: g sin(theta) along the road, g cos(theta)
    # along its normal, seen in A axes pitched by the frame pitch mu (nose up +)
    th = math.atan(0.05)
    for o, t in ((o0, 0.0), (o1, th)):
        mu = o["pitch_frame_mu_rad"]
        want = 9.81 * math.sin(t) * math.cos(mu) + 9.81 * math.cos(t) * math.sin(mu)
        assert o["specific_force_ref_a_mps2"][0] == pytest.approx(want, abs=2e-3)
    for o, t in ((o0, 0.0), (o1, th)):       # attitude in the world: the frame pitch plus the grade
        assert o["pitch_rad"] == pytest.approx(-(o["pitch_frame_mu_rad"] + t), abs=1e-9)


def _run(track, scenario, tmp_path=None, **kw):
    from firmware_sim.rider import Rider
    rider = Rider(track, seed=kw.pop("seed", 0), n_laps=kw.get("laps") or 1) if scenario == "lap" else ScenarioRider(scenario)
    res = run_simulation(make_plant(track, None), rider, track, effects=[], seed=0, scenario=scenario,
                         out_csv=None if tmp_path is None else f"{tmp_path}.csv", **kw)
    return res, rider


def test_roll_step_counter_steers_then_settles(track):
    """7.4.2: roll 0 -> 50 deg at 20 m/s: steer left first (counter-steer, + about the axis) to lean
    right, then into the turn; settles at the set-point with the steer pointing into the turn."""
    res, rider = _run(track, "roll_step")
    c = res.truth_columns
    t, roll, steer = c["t_s"], np.degrees(c["roll_rad"]), np.degrees(c["steer_rad"])
    early = (t > 0.2) & (t < 0.5)
    assert steer[early].max() > 0.05                       # counter-steer to the left
    assert roll[-1] == pytest.approx(50.0, abs=1.5)
    assert steer[-1] < -0.3                                # settled: steering right, into the turn
    assert roll.max() < 55.0                               # small overshoot


def test_steady_turn_holds_roll_and_speed(track):
    res, _ = _run(track, "steady_turn", max_duration_s=6.0)
    c = res.truth_columns
    late = c["t_s"] > 4.0
    assert np.degrees(c["roll_rad"][late]) == pytest.approx(45.0, abs=0.5)
    assert c["speed_mps"][late] == pytest.approx(20.0, abs=0.4)
    # a right-hand turn: yaw decreasing, side forces to the right (ISO-W Fy < 0), the radius v / r
    r = np.gradient(np.unwrap(c["yaw_rad"]), c["t_s"])[late]
    assert np.all(r < 0) and np.all(c["fy_front_n"][late] < 0) and np.all(c["fy_rear_n"][late] < 0)
    radius = 20.0 / abs(np.mean(r))
    # v^2 / (g tan 45 deg) = 40.8 m for thin tyres; on the crowns the contacts move to the inside, so the
    # bike leans more for a given radius (rider.py roll target), i.e. at 45 deg it turns wider
    assert 40.8 < radius < 60.0


def test_lap_rider_rides_a_lap(track):
    """One lap of nutts_like on the truth plant: no fall, roll inside the tyres' camber range, lap time
    within 5 % of the rider's plan."""
    res, rider = _run(track, "lap", laps=1, max_duration_s=60.0)
    c = res.truth_columns
    assert rider.lap >= 1
    lap_time = float(c["t_s"][np.flatnonzero(c["lap"] >= 1)[0]])
    assert lap_time == pytest.approx(rider.plan(0).lap_time_s, rel=0.05)
    assert np.degrees(np.abs(c["roll_rad"]).max()) < 58.0
    assert c["speed_mps"].min() > 10.0


@pytest.mark.slow
def test_three_laps_deterministic_and_consistent(track, tmp_path):
    """motobs simulate --scenario lap --laps 3: the same seed gives identical files, and the laps repeat
    closely (a consistent rider, Fig. 4.23)."""
    paths = []
    for k in range(2):
        res, rider = _run(track, "lap", tmp_path / f"run{k}", laps=3, seed=7, max_duration_s=200.0)
        paths.append(res.paths)
    for kind in ("measured", "truth"):
        assert paths[0][kind].read_bytes() == paths[1][kind].read_bytes()
    c = res.truth_columns
    starts = c["t_s"][np.flatnonzero(np.diff(c["lap"]) > 0) + 1]
    laps = np.diff(np.concatenate([[0.0], starts]))
    assert len(laps) == 3
    assert np.ptp(laps) < 0.5
    assert np.all(np.abs(laps / rider.plan(0).lap_time_s - 1) < 0.05)
