"""The effect catalogue: parsing errors, and each effect changing only what its physics says."""
import numpy as np
import pytest

from firmware_sim.sensors.kinematic import straight, steady_turn
from test_fs_sensors import ORIGIN, quiet_config
from firmware_sim.effects import (CATALOGUE, EffectError, apply_to_track, list_effects,
                                  parse_effect, parse_effects, plant_modifications, sensor_modifications)
from firmware_sim.sensors import SensorSuite
from firmware_sim.track import load_track


def run(truth, effects=(), config=None, seed=5):
    mods = sensor_modifications(parse_effects(list(effects)))
    return SensorSuite(ORIGIN, seed=seed, mods=mods, config=config).measure(truth)


def changed(a, b):
    return {k for k in a if not np.array_equal(a[k], b[k])}


def test_catalogue_has_the_required_effects_and_lists_them():
    need = {"imu_engine_vibration", "gyro_bias", "wheel_radius_error", "channel_delay", "stroke_sensor_offset",
            "road_grade", "rider_lean", "tyre_lateral_grip", "mass_offset", "aero_drag", "brake_gain", "headwind"}
    assert need <= set(CATALOGUE)
    text = list_effects()
    for name, spec in CATALOGUE.items():
        assert name in text
        for p in spec.params:
            assert f"{p.name}={p.default}" in text and p.unit in text
    assert all(s.acts_in in ("sensor", "plant", "track") for s in CATALOGUE.values())


@pytest.mark.parametrize("text,match", [
    ("", "empty effect string"),
    ("wobble", "unknown effect 'wobble'"),
    ("gyro_bias:", "nothing after ':'"),
    ("gyro_bias:axis", "'axis' is not key=value"),
    ("gyro_bias:axis=", "'axis=' is not key=value"),
    ("gyro_bias:axis=w", "must be one of x, y, z, got 'w'"),
    ("gyro_bias:radps=fast", "must be a number \\(rad/s\\), got 'fast'"),
    ("gyro_bias:radps=0.9", "outside \\[-0.5, 0.5\\]"),
    ("gyro_bias:radps=nan", "outside"),
    ("gyro_bias:gain=1", "unknown parameter 'gain' \\(parameters: axis, radps\\)"),
    ("gyro_bias:radps=0.1,radps=0.2", "given twice"),
    ("channel_delay:channel=speed", "must be one of rpm"),
])
def test_effect_string_errors(text, match):
    with pytest.raises(EffectError, match=match):
        parse_effect(text)


def test_effect_string_round_trip():
    e = parse_effect(" gyro_bias:axis=x, radps=-0.02 ")
    assert e["axis"] == "x" and e["radps"] == -0.02
    assert parse_effect(e.to_string()).values == e.values
    assert parse_effect("aero_drag").values == {"scale": 1.1}


def test_gyro_bias_changes_only_its_gyro():
    truth, _ = steady_turn(duration_s=1.0)
    a, b = run(truth), run(truth, ["gyro_bias:axis=z,radps=0.02"])
    assert changed(a, b) == {"wz_radps"}
    assert np.mean(b["wz_radps"] - a["wz_radps"]) == pytest.approx(0.02, abs=2e-4)


def test_stroke_offset_changes_only_its_channel():
    truth, _ = steady_turn(duration_s=0.5)
    a, b = run(truth), run(truth, ["stroke_sensor_offset:channel=rear_stroke_mm,mm=-1.5"])
    assert changed(a, b) == {"rear_stroke_mm"}
    np.testing.assert_allclose(b["rear_stroke_mm"] - a["rear_stroke_mm"], -1.5, atol=2 * 75 / 65535)


def test_channel_delay_shifts_only_its_channel():
    truth = straight(lambda t: 10 + 2 * np.sin(2 * np.pi * 1.5 * t), duration_s=2.0)
    cfg = quiet_config()
    a, b = run(truth, config=cfg), run(truth, ["channel_delay:channel=ax_mps2,s=0.01"], config=cfg)
    assert changed(a, b) == {"ax_mps2"}
    np.testing.assert_allclose(b["ax_mps2"][8:], a["ax_mps2"][:-8], atol=2e-3)    # 0.01 s = 8 ticks
    c = run(truth, ["channel_delay:channel=gps_speed_mps,s=0.2"], config=cfg)
    assert changed(a, c) == {"gps_speed_mps"}


def _high_rpm_straight(speed):
    # 3rd gear: 40 m/s is ~12,600 rpm, 25.4 m/s ~8,000 rpm
    return straight(lambda t: np.full_like(t, speed), duration_s=2.0, gear=3)


def test_engine_vibration_lines_follow_rpm_and_touch_only_the_imu():
    cfg = quiet_config()
    truth = _high_rpm_straight(40.0)
    a, b = run(truth, config=cfg), run(truth, ["imu_engine_vibration"], config=cfg)
    assert changed(a, b) == {"ax_mps2", "ay_mps2", "az_mps2", "wx_radps", "wy_radps", "wz_radps"}
    rpm = np.median(a["rpm"][400:])
    f_rot = rpm / 60.0
    d = {k: b[k][400:] - a[k][400:] for k in ("ay_mps2", "az_mps2", "wx_radps", "wz_radps")}
    n = len(d["az_mps2"])
    freqs = np.fft.rfftfreq(n, 1 / 800)

    def line(x, f):
        spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n))) * 4 / n
        k = np.argmin(np.abs(freqs - f))
        return spec[max(k - 2, 0):k + 3].max()

    half, one = line(d["az_mps2"], 0.5 * f_rot), line(d["az_mps2"], f_rot)
    assert half > one > 0.5                               # the half order dominates near 12,670 rpm (Fig. 4.18)
    assert half > 2 * line(d["az_mps2"], 0.75 * f_rot)   # lines, not broadband
    assert line(d["az_mps2"], 0.5 * f_rot) > line(d["ay_mps2"], 0.5 * f_rot)       # z worst (Fig. 4.16)
    assert line(d["wz_radps"], 0.5 * f_rot) > 5 * line(d["wx_radps"], 0.5 * f_rot)  # omega_1 nearly clean
    # low-frequency error: z reads low for as long as the rpm is high (Fig. 4.17)
    assert np.mean(d["az_mps2"]) == pytest.approx(-3.0, abs=0.6)       # lf_z_mps2 at ~rpm_ref
    # much weaker at 8,000 rpm
    low = _high_rpm_straight(25.4)
    c0, c1 = run(low, config=cfg), run(low, ["imu_engine_vibration"], config=cfg)
    dz_low = c1["az_mps2"][400:] - c0["az_mps2"][400:]
    assert np.std(dz_low) < 0.3 * np.std(d["az_mps2"])
    assert abs(np.mean(dz_low)) < 0.3


def test_plant_modifications_collect_plant_effects():
    assert plant_modifications([]).is_nominal
    effs = parse_effects(["wheel_radius_error:wheel=rear,scale=0.98", "rider_lean:m_per_rad=0.1",
                          "tyre_lateral_grip:wheel=front,scale=0.8", "mass_offset:kg=12,x_m=0.5,z_m=0.9",
                          "aero_drag:scale=1.2", "brake_gain:wheel=rear,scale=0.7",
                          "headwind:mps=4", "gyro_bias"])
    m = plant_modifications(effs, start_heading_rad=-np.pi / 2)     # start straight heading south
    assert m.rolling_radius_scale == {"front": 1.0, "rear": 0.98}
    assert m.rider_lean_m_per_rad == 0.1
    assert m.tyre_scaling["front"] == pytest.approx({"LMUY": 0.8, "LKY": 0.8, "LKYC": 0.8, "PVY3": 1.25, "PVY4": 1.25})
    assert m.tyre_scaling["rear"]["LMUY"] == 1.0
    assert m.added_masses == [(12.0, (0.5, 0.0, 0.9))]
    assert m.cda_scale == 1.2 and m.brake_gain == {"front": 1.0, "rear": 0.7}
    np.testing.assert_allclose(m.wind_enu_mps, (0.0, 4.0), atol=1e-12)   # blowing north, against the bike
    s = sensor_modifications(effs)
    assert s.gyro_bias_radps[2] == 0.01 and s.vibration is None


def test_road_grade_swaps_in_the_elevation_profile():
    track = load_track("nutts_like")
    assert apply_to_track(track, []) is track
    graded = apply_to_track(track, parse_effects(["road_grade:scale=0.5"]))
    z = graded.elevation_m(np.linspace(0, track.length_m, 2000))
    assert 3.5 < np.ptp(z) < 4.5
    assert graded.length_m == track.length_m
    with pytest.raises(EffectError, match="no elevation profile 'everest'"):
        apply_to_track(track, parse_effects(["road_grade:profile=everest"]))
