"""The assembled thesis observer (observer/estimator/thesis_observer.py): fast checks on the foundation's
kinematically consistent synthetic log and on modified copies of it; the several-seed lap evaluation
against simulator truth is the slow test at the end."""
from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from observer.api import ESTIMATE_NAMES, make_core
from observer.estimator.thesis_observer import OUT_NAMES, STEP_KEYS, ThesisObserver
from observer.io.csvlog import LogData, read_log, write_log
from observer.io.offline import run_offline
from observer.io.synthetic import synthetic_log

G = 9.81


@pytest.fixture(scope="module")
def core():
    return ThesisObserver()


@pytest.fixture(scope="module")
def syn(tmp_path_factory, core):
    """The synthetic log with the wheel radii of the observer's tyres (MF effective rolling radius at
    the static loads), so that wheel speed and road speed agree as the model sees them."""
    from observer.tyre.mf62_scalar import tyre_scalar
    from observer.tyre.params import load_tir
    r_f = tyre_scalar(load_tir(core.bike.front.tir).to_vector(), 1311.0, 0.0, 0.0, 0.0, 20.0, 0.0)[7]
    r_r = tyre_scalar(load_tir(core.bike.rear.tir).to_vector(), 1338.0, 0.0, 0.0, 0.0, 20.0, 0.0)[7]
    path = tmp_path_factory.mktemp("thesis") / "syn.csv"
    write_log(path, synthetic_log(12.0, seed=3, r_front_m=r_f, r_rear_m=r_r))
    return read_log(path)


def _reference(t):
    """The synthetic log's prescribed motion (observer/io/synthetic.py)."""
    tau = t - t[0]
    v = 22.0 + 8.0 * np.sin(2 * np.pi * tau / 8.0)
    psi_dot = -0.45 * np.sin(2 * np.pi * tau / 6.0)
    return v, psi_dot, np.arctan(-v * psi_dot / G)


def _modified(log: LogData, **changes) -> LogData:
    cols = {k: v.copy() for k, v in log.columns.items()}
    for name, fn in changes.items():
        cols[name] = fn(cols["t_s"], cols[name])
    return LogData(cols, path=log.path)


def test_core_registered_for_the_daemon():
    from observer.api import CORE_FACTORIES
    assert CORE_FACTORIES["thesis"].startswith("observer.estimator.thesis_observer:")


def test_estimates_follow_the_prescribed_motion(core, syn):
    est = core.run_log(syn)
    t = est["t_s"]
    v, psi_dot, phi = _reference(t)
    ok = t > t[0] + 2.0
    assert np.all(np.isfinite(est["speed_mps"][ok]))
    speed_rmse = np.sqrt(np.mean((est["speed_mps"][ok] - v[ok]) ** 2))
    yaw_rate_rmse = np.sqrt(np.mean((est["yaw_rate_radps"][ok] - psi_dot[ok]) ** 2))
    # the point-mass lean atan(v psi'/g) is not the bike's (tyre width, rider): a few degrees apart
    roll_rmse = np.degrees(np.sqrt(np.mean((est["roll_rad"][ok] - phi[ok]) ** 2)))
    # the synthetic inputs (throttle, brakes, strokes) are formulas, not a vehicle's: the model's own
    # acceleration is off by up to ~1 m/s^2 and the wheel-speed filter carries the difference (1.15 m/s
    # since the steer row q11 follows the log's formula steer stroke, 1.44 since the fork row's dynamic
    # band follows its formula fork stroke to 20 Hz; 1.48 with the clutch judged from the engine speed;
    # 1.72 with the accelerometer lateral-velocity correction, because this log's accelerometers are
    # the point-mass formula (a_y = 0 at atan(v psi'/g)), not those of a bike leaning on its tyre
    # profiles; on simulated laps 0.03 m/s, asserted in the slow test)
    assert speed_rmse < 1.9, speed_rmse
    # of a +-0.45 rad/s yaw rate to 54 deg of roll (0.17 since q11 follows the log's formula steer
    # stroke, which is not the steer of its prescribed motion)
    assert yaw_rate_rmse < 0.2, yaw_rate_rmse
    assert roll_rmse < 6.0, roll_rmse
    # the tyre loads carry the whole weight on average (level road, no lift at these speeds): to 7 %
    # here, because the 3 Hz stroke correction makes the model follow the log's formula fork and rear
    # strokes, and the steer observer (rider torque as a state) its formula steer, neither of which is
    # a vehicle's: the torque observer needs the rider's full 100 N m to hold the formula steer against
    # the prescribed roll (6.6 %; 5.x % before the torque state). On simulated laps the mean total load
    # is within 0.2 % of the truth's, asserted to 1 % in the slow lap test.
    fz = est["fz_front_n"][ok] + est["fz_rear_n"][ok]
    m = core.forces.total_mass_kg
    assert abs(np.mean(fz) / (m * G) - 1.0) < 0.07
    # turning right (psi' < 0) needs lateral force to the right (ISO y left: Fy < 0), and vice versa
    right = psi_dot[ok] < -0.3
    left = psi_dot[ok] > 0.3
    fy = est["fy_front_n"][ok] + est["fy_rear_n"][ok]
    assert np.mean(fy[right]) < -500 and np.mean(fy[left]) > 500
    # Fy ~ m v psi' (steady turning); the prescribed motion is not a vehicle's (54 deg of roll
    # reversed every 3 s, inputs from formulas) and the model's yaw rate lags it: within 25 %
    slope = np.sum(fy * (m * v[ok] * psi_dot[ok])) / np.sum((m * v[ok] * psi_dot[ok]) ** 2)
    assert abs(slope - 1.0) < 0.25, slope


def _rear_slip_velocity(est):
    return np.tan(est["slip_angle_rear_rad"]) * est["speed_mps"]


@pytest.fixture(scope="module")
def core_no_lv(tmp_path_factory):
    """The observer with the accelerometer lateral-velocity correction off (the rest as configured)."""
    import yaml
    from observer.config import config_path
    d = yaml.safe_load(Path(config_path("observer.yaml")).read_text())
    d["thesis_observer"]["lateral_velocity"]["enabled"] = False
    p = tmp_path_factory.mktemp("nolv") / "observer.yaml"
    p.write_text(yaml.safe_dump(d))
    return ThesisObserver(p)


def _lv_effect(core, core_no_lv, log, changed):
    """What the lateral-velocity correction adds to the rear lateral slip velocity's response to a
    changed log (the accelerometers also move the rider CoM of eq. 4.11, in both cores)."""
    with_lv = _rear_slip_velocity(core.run_log(changed)) - _rear_slip_velocity(core.run_log(log))
    without = _rear_slip_velocity(core_no_lv.run_log(changed)) - _rear_slip_velocity(core_no_lv.run_log(log))
    return with_lv - without


def test_lateral_acceleration_pulse_moves_the_lateral_velocity(core, core_no_lv, syn):
    """Accelerometer lateral-velocity correction: 0.5 m/s^2 more a_y (left) for 0.2 s near upright is
    0.1 m/s more lateral velocity to the left at the IMU; the model's rear lateral slip velocity takes
    part of it (per-tick gain, against its own tyre forces: ~0.012 m/s) and lets it go again once the
    difference has passed the high-pass (0.3 s)."""
    t = syn.columns["t_s"]
    t1 = t[0] + 5.9                          # the synthetic roll is near 0 at 6 s
    d = _lv_effect(core, core_no_lv, syn,
                   _modified(syn, ay_mps2=lambda tt, x: x + np.where((tt >= t1) & (tt < t1 + 0.2), 0.5, 0.0)))
    k_end = np.searchsorted(t, t1 + 0.2)
    assert 0.005 < d[k_end] < 0.1, d[k_end]
    later = t > t1 + 2.0
    assert np.max(np.abs(d[later])) < 0.3 * d[k_end], np.max(np.abs(d[later]))


def test_constant_lateral_accelerometer_offset_changes_nothing_lasting(core, core_no_lv, syn):
    """A constant a_y offset (sensor bias; the rider's hang-off as the accelerometer sees it) is taken
    out by the high-pass of the lateral-velocity correction: after a few time constants it adds
    nothing to the rear slip velocity."""
    t = syn.columns["t_s"]
    t1 = t[0] + 3.0
    d = np.abs(_lv_effect(core, core_no_lv, syn, _modified(syn, ay_mps2=lambda tt, x: x + np.where(tt >= t1, 0.3, 0.0))))
    early = (t > t1) & (t < t1 + 0.5)
    late = t > t1 + 3.0
    assert np.max(d[early]) > 0.003, np.max(d[early])
    assert np.median(d[late]) < 0.3 * np.max(d[early]), (np.median(d[late]), np.max(d[early]))


def test_unusable_accelerometers_leave_the_lateral_velocity_to_the_model(core, core_no_lv, syn):
    """Accelerometers judged unusable (4.6: engine vibration, here a 3 m/s^2 line at 60 Hz on a_y from
    the start) switch the lateral-velocity correction off: the estimates are those of the observer
    without it (which falls back to the surrogate for the rider CoM in the same way)."""
    shaken = _modified(syn, ay_mps2=lambda tt, x: x + 3.0 * np.sin(2 * np.pi * 60.0 * tt))
    a = core.run_log(shaken)
    b = core_no_lv.run_log(shaken)
    ok = a["t_s"] > a["t_s"][0] + 2.0
    assert np.max(a["accel_usable"][ok]) == 0.0
    for q in ("fy_front_n", "fy_rear_n", "slip_angle_rear_rad", "roll_rad", "speed_mps"):
        np.testing.assert_array_equal(a[q], b[q])


def test_steer_follows_the_steering_damper_stroke(core, syn):
    """Row q11: a steer-stroke reading 0.65 mm longer (~0.01 rad more steer left, 6.6.9 geometry)
    moves the model's steer by about half of that: the soft correction (8 Hz, kept below the wobble)
    acts against the model's own steering stiffness (trail, aligning moment, the gyro-error torque)."""
    base = core.run_log(syn)
    off = core.run_log(_modified(syn, steer_stroke_mm=lambda t, x: x + 0.65))
    ok = base["t_s"] > base["t_s"][0] + 2.0
    d = np.mean(off["steer_rad"][ok] - base["steer_rad"][ok])
    assert 0.003 < d < 0.011, d


def test_steer_torque_state_supplies_the_torque_of_a_steer_offset(core, syn):
    """Row q11 as a torque observer: a steer-stroke reading 0.65 mm longer (~0.01 rad more steer left)
    is held by steering torque, not by a standing steer error: the mean steering torque changes, and
    the model's steer follows more than half of the offset."""
    base = core.run_log(syn)
    off = core.run_log(_modified(syn, steer_stroke_mm=lambda t, x: x + 0.65))
    ok = base["t_s"] > base["t_s"][0] + 2.0
    dt_nm = np.mean(off["steer_torque_nm"][ok] - base["steer_torque_nm"][ok])
    d = np.mean(off["steer_rad"][ok] - base["steer_rad"][ok])
    assert dt_nm > 1.0, dt_nm              # more steer left needs more torque left (ISO, + left)
    assert d > 0.005, d


def test_roll_attitude_filter_integrates_the_gyro(core, syn):
    """The attitude filter's roll (phi' = w1 - mu w3, slow anchor): a roll-rate gyro reading
    0.01 rad/s more for 1 s moves the roll estimate by ~0.01 rad, which then decays only with the
    anchor (5 s, and gated: only while the roll is steady and below 20 deg, which this log's +-54 deg
    weave seldom is), so more than half of it is still there 3 s later."""
    base = core.run_log(syn)
    t = syn.columns["t_s"]
    t1 = t[0] + 4.0
    off = core.run_log(_modified(syn, wx_radps=lambda tt, x: x + np.where((tt >= t1) & (tt < t1 + 1.0), 0.01, 0.0)))
    d = off["roll_rad"] - base["roll_rad"]
    k = np.searchsorted(base["t_s"], t1 + 4.0)
    assert 0.005 < d[k] < 0.012, d[k]


def test_daemon_path_equals_batch_path(core, syn):
    """step(sample) through the daemon's exact (quantised) samples agrees with the batch kernel."""
    batch = core.run_log(syn)
    daemon = run_offline(syn, core)
    assert set(ESTIMATE_NAMES) <= set(daemon)
    n = min(len(batch["t_s"]), len(daemon["t_s"]))
    ok = np.isfinite(batch["speed_mps"][:n]) & np.isfinite(daemon["speed_mps"][:n])
    assert ok.sum() > 0.9 * n
    # quantisation to the DBC resolution is the only difference: small almost everywhere (on this
    # synthetic log, whose inputs are formulas, the wheel gate can decide a sample differently)
    d = np.abs(batch["speed_mps"][:n][ok] - daemon["speed_mps"][:n][ok])
    assert np.median(d) < 0.01 and np.percentile(d, 95) < 0.3, (np.median(d), np.percentile(d, 95))
    assert np.max(np.abs(batch["roll_rad"][:n][ok] - daemon["roll_rad"][:n][ok])) < math.radians(1.0)


def test_step_keys_are_estimates_and_innovations():
    assert STEP_KEYS[:len(ESTIMATE_NAMES)] == ESTIMATE_NAMES
    for c in ("fork", "swingarm", "wx", "wy", "wz", "wheel_front", "wheel_rear", "roll"):
        for pre in ("innov_", "innov_var_", "nis_", "innov_used_"):
            assert f"{pre}{c}" in OUT_NAMES
        assert f"innov_{c}" in STEP_KEYS and f"nis_{c}" in STEP_KEYS


def test_innovations_and_nis(core, syn):
    est = core.run_log(syn)
    ok = est["t_s"] > est["t_s"][0] + 2.0
    for c in ("fork", "swingarm", "wx", "wy", "wz"):
        used = est[f"innov_used_{c}"][ok] > 0.5
        assert used.mean() > 0.99, c
        nis = est[f"nis_{c}"][ok][used]
        assert np.all(np.isfinite(nis)) and np.all(nis >= 0)
        assert np.all(est[f"innov_var_{c}"][ok] > 0)
    # wheel channels: held pulse samples carry no NIS (NaN), new ones do
    nf = est["nis_wheel_front"][ok]
    assert np.isfinite(nf).mean() > 0.05


def test_fork_sensor_offset_shows_in_the_fork_innovation(core, syn):
    base = core.run_log(syn)
    off = core.run_log(_modified(syn, fork_mm=lambda t, x: x + 5.0))
    ok = base["t_s"] > base["t_s"][0] + 6.0
    # 5 mm more compression read -> q1 reads 5 mm lower. The soft correction (3 Hz, against the
    # model's own fork spring) moves the model part of the way; the innovation carries about half
    # the offset (which is what discovery fits as a stroke-sensor offset)
    d_nu = np.mean(off["innov_fork"][ok] - base["innov_fork"][ok])
    assert -0.0045 < d_nu < -0.0015, d_nu
    d_q1 = np.mean(off["fork_extension_m"][ok] - base["fork_extension_m"][ok])
    assert -0.0052 < d_q1 < 0.0, d_q1


def test_abs_acts_when_the_front_wheel_locks(core, syn):
    """Front wheel under-rotating by 15 % during braking: slip against the axle speed < target -> ABS."""
    t = syn.columns["t_s"]
    brake = syn.columns["brake_front_bar"] > 5.0
    window = brake & (t > 3.0)
    assert window.sum() > 200
    lock = _modified(syn, wheel_front_radps=lambda tt, x: np.where(window, 0.85 * x, x))
    est = core.run_log(lock)
    base = core.run_log(syn)
    # unmodified: ABS acts much less (the synthetic log's brakes are formulas, so the model's axle
    # speed is off by a few per cent under hard braking and ABS acts there too)
    assert np.mean(base["abs_front_factor"][window] < 1.0) < 0.5 * np.mean(est["abs_front_factor"][window] < 1.0)
    assert np.max(est["observer_resets"]) == 0
    kap = est["slip_ratio_meas_front"][window]
    assert np.median(kap) < -0.1
    f = est["abs_front_factor"][window]
    assert np.min(f) < 0.9
    # factor = 1 + Kabs (kappa - target) where active (thesis worked example: Kabs 2, target -0.05)
    active = f < 1.0
    assert np.all(f[active] >= 0.0)


def test_tc_reduces_torque_when_the_rear_wheel_spins(core, syn):
    t = syn.columns["t_s"]
    spin = (t > 6.0) & (t < 7.0)
    est = core.run_log(_modified(syn, wheel_rear_radps=lambda tt, x: np.where(spin, 1.3 * x, x)))
    base = core.run_log(syn)
    assert np.max(base["tc_torque_reduction_nm"][t > t[0] + 2]) == 0.0
    assert np.max(est["tc_torque_reduction_nm"][spin]) > 0.0
    assert np.median(est["slip_ratio_meas_rear"][spin]) > 0.2


def test_lost_ticks_are_caught_up(core, syn):
    """Removing 40 consecutive ticks (50 ms) does not throw the speed off."""
    cols = {k: np.delete(v, np.s_[4000:4040]) for k, v in syn.columns.items()}
    est = core.run_log(LogData(cols, path="gap"))
    v, _, _ = _reference(est["t_s"])
    after = (est["t_s"] > 5.05) & (est["t_s"] < 6.0)
    base = core.run_log(syn)
    tb = base["t_s"]
    ref = np.interp(est["t_s"][after], tb, base["speed_mps"])
    assert np.max(np.abs(est["speed_mps"][after] - ref)) < 0.5


def test_estimate_cli_writes_the_columns(tmp_path, syn):
    log = tmp_path / "syn.csv"
    write_log(log, syn.columns)
    out = tmp_path / "est.csv"
    mcap = tmp_path / "est.mcap"
    r = subprocess.run([sys.executable, "-m", "observer.cli.main", "estimate", str(log), "--out", str(out),
                        "--mcap", str(mcap)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    header = out.read_text().split("\n", 1)[0].split(",")
    assert header[0] == "t_s"
    for name in ESTIMATE_NAMES + ("innov_wx", "nis_wheel_front", "camber_thrust_front_n", "fy_fz_front"):
        assert name in header
    from observer.io.mcap_log import read_messages
    topics = {topic for topic, _, _ in read_messages(mcap)}
    assert {"/observer/estimate", "/observer/tc_abs"} <= topics


def test_make_core_builds_the_thesis_core():
    c = make_core("thesis", None)
    assert isinstance(c, ThesisObserver)


# ----------------------------------------------------------------------------- slow: simulated laps
@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_acceptance_on_simulated_laps(tmp_path, seed):
    """Issue 7 acceptance: 3 laps of the default track per seed, clean data."""
    from observer.demo import simulate_lap
    from observer.estimator.evaluation import align, compare, read_csv_columns
    # MOTOBS_OBSERVER_LAP_CACHE: a folder with lap3_s<seed>.csv (+ .truth.csv) made by
    # `motobs simulate --scenario lap --laps 3 --seed <seed>` with the present simulator
    cache = os.environ.get("MOTOBS_OBSERVER_LAP_CACHE")
    if cache and (Path(cache) / f"lap3_s{seed}.truth.csv").exists():
        log = Path(cache) / f"lap3_s{seed}.csv"
    else:
        log = tmp_path / f"lap{seed}.csv"
        simulate_lap(log, seed=seed, laps=3)
    est = ThesisObserver().run_log(log)
    truth = read_csv_columns(str(log)[:-4] + ".truth.csv")
    res = compare(est, truth)
    m = res["metrics"]
    print(seed, m)
    assert m["speed_mps"] <= 0.3
    assert m["roll_deg"] <= 1.0
    assert m["slip_angle_front_deg"] <= 0.3 and m["slip_angle_rear_deg"] <= 0.3
    assert m["fy_rear_rel"] <= 0.10
    # no drift: the last lap is no worse than the first by more than the noise
    # (whole laps only: the log ends a sample or so into the next one)
    laps = {k: v for k, v in res["laps"].items() if v["n"] > 0.5 * max(w["n"] for w in res["laps"].values())}
    first, last = laps[min(laps)], laps[max(laps)]
    assert last["roll_rad_rmse"] < first["roll_rad_rmse"] + math.radians(0.3)
    assert last["speed_mps_rmse"] < first["speed_mps_rmse"] + 0.1
    # the tyre loads carry the truth's total load on average (within 0.2 % on seeds 1-3)
    idx = align(est, truth)
    keep = truth["t_s"] > truth["t_s"][0] + 2.0
    fz_est = (est["fz_front_n"] + est["fz_rear_n"])[idx][keep]
    fz_true = (truth["fz_front_n"] + truth["fz_rear_n"])[keep]
    assert abs(np.mean(fz_est) / np.mean(fz_true) - 1.0) < 0.01
    # measured on seeds 1-3 (session 3: clutch judged from the engine speed, accelerometer lateral
    # velocity): Fz front 2.4 %, rear 2.6-2.7 %, Fy front 8.5-8.6 %, Fy rear 5.2-5.3 %, slip angles
    # 0.087 / 0.155 deg, roll 0.22-0.29 deg, speed 0.024 m/s. Session 2: Fz front 2.8-2.9 %, rear
    # 4.5-5.5 %, Fy front 10.5 %; session 1: 4.0-4.3 %, 4.8-5.7 %, 15.8-16.0 %. The rear Fz error was
    # the down-shift blip driving the rear wheel through a pulled clutch; the front Fy error the
    # model's lateral velocity in roll-in under braking, which only the accelerometers measure.
    assert m["fz_front_rel"] <= 0.05
    assert m["fz_rear_rel"] <= 0.05
    assert m["fy_front_rel"] <= 0.10
