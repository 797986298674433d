"""Rider planning: lap time, friction ellipse, gears, roll target, seeded consistency, set-point shaping."""
import numpy as np
import pytest

from firmware_sim.drivetrain import load_drivetrain
from firmware_sim.rider import (LimitModel, RateLimitedLowPass, Rider, RiderObservation, lap_variations,
                                load_rider_params, plan_speed_profile, roll_target_rad)
from firmware_sim.track import load_track


@pytest.fixture(scope="module")
def track():
    return load_track("nutts_like")


@pytest.fixture(scope="module")
def params():
    return load_rider_params()


@pytest.fixture(scope="module")
def profile(track, params):
    return plan_speed_profile(track, params)


def test_table_6_1_ratios():
    dt = load_drivetrain()
    assert dt.gear_ratios[0] == pytest.approx(32 / 12) and dt.gear_ratios[5] == pytest.approx(28 / 24)
    assert dt.primary_ratio == pytest.approx(76 / 36) and dt.final_ratio == pytest.approx(42 / 14)
    # 6th gear, 14,000 rpm: wheel speed in rad/s
    assert float(dt.overall_ratio(6)) == pytest.approx(28 / 24 * 76 / 36 * 3.0)


def test_default_lap_time_in_range(profile):
    assert 35.0 <= profile.lap_time_s <= 45.0
    assert profile.v_mps.min() == pytest.approx(np.sqrt(LimitModel(load_rider_params()).a_lat_max * 17.0), rel=1e-3)
    assert profile.v_mps.min() < 14.5      # the slowest corner: "minimum speed of less than 14 m/s" (4.8)


def test_profile_stays_inside_friction_ellipse(profile, params):
    lim = LimitModel(params)
    v, ax, ay = profile.v_mps, profile.ax_mps2, profile.ay_mps2
    assert np.all(np.abs(ay) <= lim.a_lat_max * (1 + 1e-6))
    # braking: tyre deceleration (drag removed) within the ellipse (grid discretisation tolerance)
    brake = ax < 0
    tyre = -ax[brake] - lim.drag_n(v[brake]) / lim.mass
    allowed = lim.a_brake * lim.ellipse(v[brake], profile.kappa_per_m[brake])
    assert np.all(tyre <= allowed + 0.35)
    assert tyre.max() > 0.8 * lim.a_brake          # he does brake hard somewhere


def test_corner_events_are_ordered(profile, track):
    assert len(profile.corners) == 7
    for c in profile.corners:
        assert c.turn in ("left", "right")
        L = track.length_m
        if not np.isnan(c.braking_s_m):
            assert (c.apex_s_m - c.braking_s_m) % L < 200
        assert (c.apex_s_m - c.turn_in_s_m) % L < 100
        assert (c.drive_s_m - c.apex_s_m) % L < 100
    hairpin = min(profile.corners, key=lambda c: c.apex_speed_mps)
    assert hairpin.turn == "right" and hairpin.min_radius_m == pytest.approx(17.0, rel=1e-3)


def test_gears_respect_shift_rpm(profile, params):
    dt = params.drivetrain
    rpm = dt.rpm_from_wheel(profile.v_mps / LimitModel(params).r_rear, profile.gear)
    assert rpm.max() <= params.p("shifting", "upshift_rpm") + 1
    assert profile.gear.min() == 1 and profile.gear.max() >= 3    # straights end near 3rd gear's shift speed
    # down-shifts only while braking
    down = np.flatnonzero(np.diff(profile.gear) < 0) + 1
    assert np.all(profile.ax_mps2[down] <= 0)


def test_roll_target():
    v, k = 20.0, -1 / 50.0                  # right-hand turn
    phi = roll_target_rad(v, k)
    assert phi == pytest.approx(np.arctan(v * v / 50 / 9.81))
    assert phi > 0                          # ISO: leaning right
    assert roll_target_rad(v, -k) == pytest.approx(-phi)
    wide = roll_target_rad(v, k, com_height_m=0.6, crown_radius_m=0.075)
    assert wide > phi                       # wide tyres need more lean
    # the resultant passes through the contact: H sin(phi) / (rc + H cos(phi)) = v^2 kappa / g
    H = 0.6 - 0.075
    assert H * np.sin(wide) / (0.075 + H * np.cos(wide)) == pytest.approx(v * v / 50 / 9.81, rel=1e-9)


def test_lap_variation_is_seeded_and_small(track, params):
    a = lap_variations(params, 7, 4)
    b = lap_variations(params, 7, 4)
    c = lap_variations(params, 8, 4)
    assert a == b and a != c
    times = [plan_speed_profile(track, params, v).lap_time_s for v in a]
    assert np.ptp(times) > 0
    assert np.ptp(times) / np.mean(times) < 0.02      # a consistent rider (Fig. 4.23)


def test_set_point_shaping_rate_limit_and_low_pass():
    f = RateLimitedLowPass(1.2, 0.15)
    dt = 1 / 800
    ys = [f.step(np.radians(50), dt) for _ in range(int(3 / dt))]
    lim_trace = np.array(ys)
    # slope never exceeds the rate limit; final value reached
    assert np.max(np.diff(lim_trace)) / dt <= 1.2 + 1e-9
    assert lim_trace[-1] == pytest.approx(np.radians(50), abs=1e-3)
    # after the ramp ends (0.727 s) the low pass approaches with tau = 0.15 s
    g = RateLimitedLowPass(1e9, 0.15)
    y = [g.step(1.0, dt) for _ in range(int(0.15 / dt))]
    assert y[-1] == pytest.approx(1 - np.exp(-1), abs=2e-3)


def test_command_interface_on_the_racing_line(track, params):
    rider = Rider(track, params, seed=1, n_laps=1)
    st = rider.start_state()
    plan = rider.plan(0)
    # follow the plan kinematically for a few steps (observation only; no plant here)
    cmds = []
    for i in range(5):
        t = i / 800
        s = st["speed_mps"] * t
        x, y = track.position(s)
        obs = RiderObservation(t, x, y, track.heading(s), st["speed_mps"], st["roll_rad"], 0.0, 9000.0)
        cmds.append(rider.command(t, obs))
    c = cmds[-1]
    assert 0.0 <= c.throttle <= 1.0 and c.brake_front_bar >= 0 and c.brake_rear_bar >= 0
    assert c.gear == int(plan.gear[0]) and c.clutch == 0.0
    assert plan.ax_mps2[0] > 0 and c.throttle > 0        # the start is on a straight: he is accelerating


def test_shifter_cut_and_blip():
    from firmware_sim.control import Shifter
    sh = {"upshift_rpm": 13800.0, "downshift_target_rpm": 12800.0, "upshift_cut_s": 0.06,
          "downshift_clutch_s": 0.25, "downshift_blip_s": 0.12, "downshift_blip_pct": 30.0,
          "min_time_between_shifts_s": 0.35}
    s = Shifter(sh, 6, 3)
    s.request(1.0, 13900.0, 0.0, braking=False)
    trace = [s.overlay(1.0 + k / 1600, 0.8) for k in range(200)]
    thr = np.array([a for a, _, _ in trace])
    gears = np.array([g for _, _, g in trace])
    assert np.all(thr[:96] == 0.0) and thr[-1] == 0.8          # throttle closed for 0.06 s
    assert gears[0] == 3 and gears[-1] == 4 and np.count_nonzero(np.diff(gears)) == 1
    s.request(1.1, 9000.0, 11000.0, braking=True)              # too soon after the last shift
    assert s.kind == ""
    s.request(2.0, 9000.0, 11000.0, braking=True)
    trace = [s.overlay(2.0 + k / 1600, 0.0) for k in range(600)]
    thr = np.array([a for a, _, _ in trace])
    clutch = np.array([c for _, c, _ in trace])
    t = np.arange(600) / 1600
    assert np.all(thr[(t >= 0.04) & (t < 0.16)] == 0.3) and np.all(thr[t >= 0.17] == 0.0)   # the blip
    assert np.all(clutch[t < 0.15] == 1.0) and clutch[-1] == 0.0                          # pull, release
    assert trace[-1][2] == 3


def test_scenarios_set_points_and_ends():
    from firmware_sim.control import RiderObservation
    from firmware_sim.scenarios import SCENARIO_NAMES, ScenarioRider
    dt = load_drivetrain()
    c4 = ScenarioRider("coastdown_4th")
    st = c4.start_state()
    assert st["gear"] == 4 and st["clutch"] == 0.0
    rpm0 = float(dt.rpm_from_wheel(st["speed_mps"] / LimitModel(c4.params).r_rear, 4))
    assert rpm0 == pytest.approx(14000.0)                      # 6.7: from 14,000 rpm in 4th
    obs = lambda t, v, rpm, roll=0.0: RiderObservation(t, 0.0, 0.0, 0.0, v, roll, 0.0, rpm)
    assert not c4.finished(obs(1.0, 40.0, 8000.0)) and c4.finished(obs(1.0, 10.0, 2990.0))
    cmd = c4.command(0.0, obs(0.0, st["speed_mps"], 14000.0))
    assert cmd.throttle == 0.0 and cmd.clutch == 0.0 and cmd.gear == 4
    fw = ScenarioRider("coastdown_freewheel")
    assert fw.command(0.0, obs(0.0, 51.0, 3000.0)).clutch == 1.0
    assert fw.finished(obs(3.0, 7.9, 0.0))
    step = ScenarioRider("roll_step")
    assert step.roll_set_point(0.1) == 0.0 and step.roll_set_point(0.2) == pytest.approx(np.radians(50))
    # before the step the rider holds the roll; after it he steers left (positive) to lean right
    step.command(0.0, obs(0.0, 20.0, 10000.0))
    assert step.command(0.3, obs(0.3, 20.0, 10000.0)).steer_torque_nm > 0
    turn = ScenarioRider("steady_turn")
    assert turn.roll_set_point(5.0) == pytest.approx(np.radians(45))
    with pytest.raises(ValueError, match="unknown scenario"):
        ScenarioRider("wheelie")
    assert set(SCENARIO_NAMES) | {"lap"} == {"lap", "coastdown_freewheel", "coastdown_4th", "steady_turn",
                                            "roll_step", "straight"}


def test_fast_projection_matches_exact(track):
    rng = np.random.default_rng(11)
    for s in rng.uniform(0, track.length_m, 100):
        lat = rng.uniform(-5, 5)
        x, y = track.lateral_to_xy(np.array([s]), np.array([lat]))
        s2, l2 = track.project_near(float(x[0]), float(y[0]), (s + rng.uniform(-15, 15)) % track.length_m)
        assert abs((s2 - s + track.length_m / 2) % track.length_m - track.length_m / 2) < 5e-4
        assert l2 == pytest.approx(lat, abs=5e-4)


def test_grade_slows_the_climbs(track, params, profile):
    hilly = track.with_elevation("nutts_8m", scale=3.0)
    p = plan_speed_profile(hilly, params)
    grade = hilly.grade(p.s_m)
    # on a long climb the bike accelerates less than on the flat
    climb = (grade > 0.02) & (profile.ax_mps2 > 0.5) & (p.ax_mps2 > 0)
    assert climb.sum() > 20
    assert np.mean(p.ax_mps2[climb]) < np.mean(profile.ax_mps2[climb])
    assert p.lap_time_s != pytest.approx(profile.lap_time_s, abs=1e-3)


def test_profile_follows_the_limits_where_it_accelerates(profile, params):
    """Where the bike accelerates and is not cornering-limited, dv^2/ds/2 equals the drive limit."""
    lim = LimitModel(params)
    v, ax, k = profile.v_mps, profile.ax_mps2, profile.kappa_per_m
    straight_accel = (ax > 0.3) & (np.abs(k) < 1e-6)
    assert straight_accel.sum() > 100
    ratio = ax[straight_accel] / lim.accel(v[straight_accel], 0.0)
    # the central-difference ax blurs the kinks of the gear envelope and the ends of each run
    assert np.mean(np.abs(ratio - 1) < 0.05) > 0.97
    assert np.median(ratio) == pytest.approx(1.0, abs=0.01)


def test_lap_rider_commands_along_the_plan(track, params):
    """The rider's command stream when the observations follow his own plan exactly (prescribed
    observations, no plant): laps are counted at the line, he brakes where the plan decelerates,
    throttles where it accelerates, cuts on up-shifts and pulls the clutch and blips on down-shifts."""
    rider = Rider(track, params, seed=2, n_laps=1)
    plan = rider.plan(0)
    r = LimitModel(params).r_rear
    dt_tab = params.drivetrain
    rate = 1600.0
    t_end = plan.lap_time_s + 0.5
    gear = int(plan.gear[0])
    log = []
    for k in range(int(t_end * rate)):
        t = k / rate
        s = float(np.interp(t % plan.lap_time_s, plan.t_s, plan.s_m))
        v = float(np.interp(s, plan.s_m, plan.v_mps))
        x, y = track.position(s)
        rpm = float(dt_tab.rpm_from_wheel(v / r, gear))
        obs = RiderObservation(t, x, y, track.heading(s), v, float(np.interp(s, plan.s_m, plan.roll_rad)), 0.0, rpm)
        c = rider.command(t, obs)
        gear = c.gear
        s_spd = (s + v * rider.c.get("speed_preview_s", 0.0)) % track.length_m   # he anticipates the plan
        log.append((t, s, c.throttle, c.brake_front_bar, c.brake_rear_bar, c.gear, c.clutch,
                    float(np.interp(s_spd, plan.s_m, plan.ax_mps2))))
    a = np.array(log)
    t, s, thr, bf, br, g, clutch, ax = a.T
    assert rider.lap == 1 and rider.distance_m == pytest.approx(track.length_m, abs=20.0)
    braking = bf > 1.0
    assert braking.any() and np.all(ax[braking] < 0)              # brakes only where the plan slows
    assert bf.max() > 12.0 and br.max() > 0.0                     # 8 m/s^2 of brakes: ~16 bar front
    assert thr.max() > 0.8
    # while braking: the down-shift blips, or the small opening that holds engine braking at his limit
    blip = np.isclose(thr[braking], 0.3)
    assert np.all(blip | (thr[braking] < 0.05))
    ups = np.flatnonzero(np.diff(g) > 0) + 1
    downs = np.flatnonzero(np.diff(g) < 0) + 1
    assert len(ups) >= 3 and len(downs) >= 3
    for i in ups:                                                 # throttle closed around the change
        assert thr[i] == 0.0
    for i in downs:                                               # clutch in; blip within the shift
        assert clutch[i] == 1.0
        window = (t >= t[i] - 0.08) & (t <= t[i] + 0.2)
        assert thr[window].max() >= 0.3 - 1e-12
