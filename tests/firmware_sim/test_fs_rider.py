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
    assert profile.gear.min() == 1 and profile.gear.max() >= 4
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
