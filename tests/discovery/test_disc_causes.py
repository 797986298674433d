"""Hidden effects planted in synthetic logs (tests/discovery/synth.py, not the simulator): the diagnosis
must name each, fit its parameter within 25 %, show a positive held-out gain, and call clean logs clean."""
import numpy as np
import pytest

from observer.discovery import innovations as innov
from observer.discovery.causes import EFFECT_PARAMETERS, REGISTRY
from observer.discovery.pipeline import diagnose_logs
from observer.discovery.signals import lowpass

from .synth import make_coast_log, make_lap_log


def run(log, **kw):
    return diagnose_logs([log], use_observer=False, **kw).as_dict()


def top(d):
    assert d["verdict"] == "effects_found", d
    f = d["findings"][0]
    assert f["gain"]["heldout"] is True and f["gain"]["metric"] == "rmse"
    assert f["gain"]["after"] < f["gain"]["before"]
    assert 0.0 <= f["confidence"] <= 1.0
    return f


def test_cause_names_and_parameters_match_the_simulator_catalogue():
    effects = pytest.importorskip("firmware_sim.effects")
    assert set(EFFECT_PARAMETERS) == set(effects.CATALOGUE)
    for name, spec in effects.CATALOGUE.items():
        assert EFFECT_PARAMETERS[name] == {p.name: p.unit for p in spec.params}, name
    assert set(REGISTRY) == set(EFFECT_PARAMETERS)


@pytest.mark.parametrize("seed", [11, pytest.param(12, marks=pytest.mark.slow), pytest.param(13, marks=pytest.mark.slow)])
def test_clean_logs_are_clean(seed):
    log, _ = make_lap_log(5.0, seed=seed)
    d = run(log)
    assert d["verdict"] == "clean", d["findings"]


@pytest.mark.parametrize("axis,bias", [("z", 0.01), pytest.param("x", -0.008, marks=pytest.mark.slow)])
def test_gyro_bias(axis, bias):
    b = {"x": (bias, 0, 0), "y": (0, bias, 0), "z": (0, 0, bias)}[axis]
    log, _ = make_lap_log(5.0, seed=21, gyro_bias=b)
    f = top(run(log))
    assert f["cause"] == "gyro_bias" and f["parameters"]["axis"] == axis
    assert f["parameters"]["radps"] == pytest.approx(bias, rel=0.25)


@pytest.mark.parametrize("wheel,scale", [("rear", 0.99), pytest.param("front", 1.015, marks=pytest.mark.slow)])
def test_wheel_radius_error(wheel, scale):
    log, _ = make_lap_log(5.0, seed=22, **{f"{wheel}_scale": scale})
    f = top(run(log))
    assert f["cause"] == "wheel_radius_error" and f["parameters"]["wheel"] == wheel
    assert abs(f["parameters"]["scale"] - scale) < 0.25 * abs(scale - 1)


def test_steer_stroke_offset():
    log, _ = make_lap_log(5.0, seed=23, steer_offset_mm=1.5)
    f = top(run(log))
    assert f["cause"] == "stroke_sensor_offset" and f["parameters"]["channel"] == "steer_stroke_mm"
    assert f["parameters"]["mm"] == pytest.approx(1.5, rel=0.25)


def test_channel_delay_on_a_wheel():
    log, _ = make_lap_log(5.0, seed=24, delays_s={"wheel_rear_radps": 0.03})
    f = top(run(log))
    assert f["cause"] == "channel_delay" and f["parameters"]["channel"] == "wheel_rear_radps"
    assert f["parameters"]["s"] == pytest.approx(0.03, rel=0.25)


def test_imu_engine_vibration_parameters_in_simulator_terms():
    # simulator convention: amp_mps2 = 0.5-order amplitude on z at rpm_ref, order1_ratio, y_ratio
    a05_10k = 6.0
    log, _ = make_lap_log(5.0, seed=25, vib={"az_mps2": (a05_10k, 0.6 * a05_10k), "ay_mps2": (0.6 * a05_10k, 0.36 * a05_10k)})
    f = top(run(log))
    p = f["parameters"]
    assert f["cause"] == "imu_engine_vibration"
    expected = a05_10k * (p["rpm_ref"] / 10000.0) ** 2
    assert p["amp_mps2"] == pytest.approx(expected, rel=0.25)
    assert p["order1_ratio"] == pytest.approx(0.6, rel=0.25)
    assert p["y_ratio"] == pytest.approx(0.6, rel=0.25)


def test_two_effects_at_once_are_both_found():
    log, _ = make_lap_log(5.0, seed=26, gyro_bias=(0, 0, 0.012), front_scale=0.985)
    d = run(log)
    causes = {f["cause"]: f for f in d["findings"]}
    assert {"gyro_bias", "wheel_radius_error"} <= set(causes)
    assert causes["gyro_bias"]["parameters"]["axis"] == "z"
    assert causes["wheel_radius_error"]["parameters"]["wheel"] == "front"


@pytest.mark.parametrize("kw,cause,key,value", [(dict(cda_scale=1.3), "aero_drag", "scale", 1.3),
                                                (dict(headwind_mps=4.0), "headwind", "mps", 4.0)])
def test_coast_down_drag_split(kw, cause, key, value):
    log, _ = make_coast_log(seed=3, **kw)
    d = run(log)
    f = top(d)
    assert f["cause"] == cause
    assert f["parameters"][key] == pytest.approx(value, rel=0.25)
    assert len([x for x in d["findings"] if x["cause"] in ("aero_drag", "headwind")]) == 1


def test_clean_coast_down_is_clean():
    log, _ = make_coast_log(seed=4)
    assert run(log)["verdict"] == "clean"


# ----------------------------------------------------------------------------- observer hook
def _fake_observer(delay_channel=None, delay_s=0.0, fork_offset_mm=0.0, wy_bias=0.0):
    """An 'observer' whose predictions are the true smooth signals: innovations carry only the planted
    errors and white noise, as a consistent filter's would."""
    def provider(columns, config_path):
        t = columns["t_s"]
        fs = 1.0 / np.median(np.diff(t))
        rng = np.random.default_rng(5)
        pred = {"fork_mm": lowpass(columns["fork_mm"], 3.0, fs),
                "wy_radps": lowpass(columns["wy_radps"], 3.0, fs) + 0.3 * np.sin(0.9 * t),
                "steer_stroke_mm": lowpass(columns["steer_stroke_mm"], 3.0, fs) + 2.0 * np.sin(0.7 * t)}
        meas = {k: v + 0.05 * rng.standard_normal(len(t)) for k, v in pred.items()}
        meas["fork_mm"] = meas["fork_mm"] + fork_offset_mm
        meas["wy_radps"] = meas["wy_radps"] + wy_bias
        if delay_channel:
            meas[delay_channel] = np.interp(t - delay_s, t, meas[delay_channel])
        nu = {k: meas[k] - pred[k] for k in pred}
        return innov.Innovations(t_s=t, nu=nu, predicted=pred)
    return provider


@pytest.fixture
def provider_reset():
    yield
    innov.register_provider(None)


def test_observer_hook_offset_bias_and_delay(provider_reset):
    log, _ = make_lap_log(4.2, seed=31)
    # the delay on a channel the observer corrects with (steer_stroke_mm is a prediction error only, whose
    # lag is the observer's own steering dynamics: not a delay candidate)
    innov.register_provider(_fake_observer(delay_channel="wy_radps", delay_s=0.02, fork_offset_mm=2.0,
                                           wy_bias=0.0))
    d = diagnose_logs([log]).as_dict()
    by = {(f["cause"], f["parameters"].get("channel", f["parameters"].get("axis"))): f for f in d["findings"]}
    assert ("stroke_sensor_offset", "fork_mm") in by
    assert by[("stroke_sensor_offset", "fork_mm")]["parameters"]["mm"] == pytest.approx(2.0, rel=0.25)
    assert ("channel_delay", "wy_radps") in by
    assert by[("channel_delay", "wy_radps")]["parameters"]["s"] == pytest.approx(0.02, rel=0.25)
    assert not any(c == "gyro_bias" for c, _ in by)


def test_observer_unavailable_is_noted(monkeypatch):
    monkeypatch.setattr(innov, "PROVIDER_MODULE", "observer.no_such_observer_module")
    log, _ = make_lap_log(3.2, seed=32)
    d = diagnose_logs([log]).as_dict()
    assert any("observer innovations unavailable" in n for n in d["notes"])


def test_imu_engine_vibration_with_the_simulators_bracket_model():
    """Lines made by firmware_sim's own vibration model (bracket resonance, rpm^p source, 1600 Hz sampling
    averaged to 800 Hz) planted in a synthetic log: the simulator's parameters come back within 25 %."""
    imu = pytest.importorskip("firmware_sim.sensors.imu")
    effects = pytest.importorskip("firmware_sim.effects")
    from observer.discovery.orders import crank_angle_rad
    e = effects.parse_effect("imu_engine_vibration:amp_mps2=6,gyro_radps=0.12")
    vib = effects.sensor_modifications([e]).vibration
    log, _ = make_lap_log(5.0, seed=27)
    t = log.t_s
    t16 = np.arange(2 * len(t)) / 1600.0
    rpm16 = np.interp(t16, t, log["rpm"])
    import inspect
    args = [t16, crank_angle_rad(t16, rpm16)]
    if "omega_crank" in inspect.signature(imu.engine_vibration).parameters:
        args.append(2 * np.pi * rpm16 / 60.0)
    acc, gyr = imu.engine_vibration(*args, vib)[:2]
    acc8 = acc.reshape(-1, 2, 3).mean(axis=1)
    gyr8 = gyr.reshape(-1, 2, 3).mean(axis=1)
    for k, ch in enumerate(("ax_mps2", "ay_mps2", "az_mps2")):
        log.columns[ch] = log.columns[ch] + acc8[:, k]
    for k, ch in enumerate(("wx_radps", "wy_radps", "wz_radps")):
        log.columns[ch] = log.columns[ch] + gyr8[:, k]
    f = top(run(log))
    p = f["parameters"]
    assert f["cause"] == "imu_engine_vibration"
    for key in ("amp_mps2", "order1_ratio", "y_ratio", "gyro_radps", "rpm_exponent"):
        assert p[key] == pytest.approx(getattr(vib, key), rel=0.25), (key, p[key], getattr(vib, key))


def _toy_observer_with_tyre_error(true_scale=1.2):
    """A stand-in observer whose steering prediction misses by an amount growing with |roll| unless the
    front tyre's lateral-grip scale is right (the shape of Fig. 5.14), with rerun() for the 5.4.1 refit."""
    def provider(columns, config_path):
        t = columns["t_s"]
        fs = 1.0 / np.median(np.diff(t))
        roll = lowpass(-np.arctan(columns["wz_radps"] * columns["wheel_rear_radps"] * 0.3204 / 9.81), 1.0, fs)
        rng = np.random.default_rng(9)
        noise = {k: 0.1 * rng.standard_normal(len(t)) for k in ("steer_stroke_mm", "fork_mm", "rear_stroke_mm")}
        measured_steer = lowpass(columns["steer_stroke_mm"], 3.0, fs)

        def innovations(scale):
            # a grip deficit needs extra steer: error ~ (1/scale - 1/true) |roll|
            pred = measured_steer - 8.0 * (1.0 / scale - 1.0 / true_scale) * np.abs(roll)
            nu = {"steer_stroke_mm": measured_steer + noise["steer_stroke_mm"] - pred,
                  "fork_mm": noise["fork_mm"], "rear_stroke_mm": noise["rear_stroke_mm"]}
            return innov.Innovations(t_s=t, nu=nu, predicted={"steer_stroke_mm": pred},
                                     estimates={"roll_rad": roll, "speed_mps": columns["gps_speed_mps"]},
                                     rerun=lambda p: innovations(p.get("tyre_lateral_grip.front.scale", 1.0)))
        return innovations(1.0)
    return provider


def test_observer_hook_refits_tyre_grip_by_golden_section(provider_reset):
    log, _ = make_lap_log(4.2, seed=33)
    innov.register_provider(_toy_observer_with_tyre_error(1.2))
    # tyre_lateral_grip is off in the default observer_refits (not identifiable with the present observer);
    # the refit machinery itself is tested here on a toy observer whose only error is the grip
    import dataclasses
    from observer.discovery.settings import load_settings
    st = dataclasses.replace(load_settings(), observer_refits=("tyre_lateral_grip",))
    d = diagnose_logs([log], st, causes=["tyre_lateral_grip"]).as_dict()
    f = top(d)
    assert f["cause"] == "tyre_lateral_grip" and f["parameters"]["wheel"] == "front"
    assert f["parameters"]["scale"] == pytest.approx(1.2, rel=0.05)


def test_estimate_csv_adapter_converts_observer_units():
    t = np.arange(1000) / 800.0
    log = {"t_s": t, "fork_mm": np.full(1000, 40.0), "wz_radps": np.zeros(1000)}
    est = {"t_s": t, "innov_fork": np.full(1000, 0.002), "innov_var_fork": np.full(1000, 1e-6),
           "innov_wz": np.full(1000, 0.01), "innov_used_wz": np.r_[np.ones(500), np.zeros(500)],
           "nis_fork": np.ones(1000), "speed_mps": np.full(1000, 30.0)}
    inn = innov.innovations_from_estimate(log, est)
    assert np.allclose(inn.nu["fork_mm"], -2.0)              # +2 mm of q1 extension = 2 mm less compression
    assert np.allclose(inn.variance["fork_mm"], 1.0)
    assert np.allclose(inn.predicted["fork_mm"], 42.0)
    assert np.isnan(inn.nu["wz_radps"][600]) and inn.nu["wz_radps"][10] == pytest.approx(0.01)
    assert inn.estimates["speed_mps"][0] == 30.0 and inn.nis_dof == 1


@pytest.mark.slow
def test_clean_logs_are_clean_on_19_of_20_seeds():
    clean = sum(run(make_lap_log(5.0, seed=100 + k)[0])["verdict"] == "clean" for k in range(20))
    assert clean >= 19


def test_gps_speed_delay_beyond_the_nominal_latency():
    # the simulator's default channel_delay: gps_speed_mps, 10 ms on top of the 0.10 s GPS latency
    log, _ = make_lap_log(5.0, seed=52, gps_latency_s=0.10 + 0.010)
    f = top(run(log))
    assert f["cause"] == "channel_delay" and f["parameters"]["channel"] == "gps_speed_mps"
    assert f["parameters"]["s"] == pytest.approx(0.010, rel=0.25)


def test_nominal_gps_latency_is_clean():
    log, _ = make_lap_log(5.0, seed=53, gps_latency_s=0.10)
    assert run(log)["verdict"] == "clean"


def test_two_logs_pool_their_laps_and_whiteness_is_reported():
    a, _ = make_lap_log(3.2, seed=61, gyro_bias=(0, 0.01, 0))
    b, _ = make_lap_log(3.2, seed=62, gyro_bias=(0, 0.01, 0))
    d = diagnose_logs([a, b], use_observer=False).as_dict()
    f = top(d)
    assert f["cause"] == "gyro_bias" and f["parameters"]["axis"] == "y"
    assert len(d["laps"]) == 2 and all(lp["heldout"] for lp in d["laps"])
    w = f["gain"]["whiteness"]
    assert w["ljung_box_q_after"] < w["ljung_box_q_before"]


def test_log_without_gps_uses_distance_laps():
    log, _ = make_lap_log(5.0, seed=63, rear_scale=0.985)
    for c in ("gps_lat_deg", "gps_lon_deg"):
        log.columns[c] = np.full(log.n, log.columns[c][0])      # no fix all session
    log.columns["gps_speed_mps"] = np.zeros(log.n)
    d = run(log)
    assert d["laps"][0]["unit"] == "laps"
    f = top(d)
    assert f["cause"] == "wheel_radius_error"
