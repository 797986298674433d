"""The log-only longitudinal force balance (observer/discovery/longitudinal.py) and its causes.

The lap logs of tests/discovery/synth.py have a speed profile but no drive line. Here the rider's
throttle, gear and brake pressures are solved so that a bike with KNOWN longitudinal parameters (CdA
scale, added mass) rides exactly that profile through the nominal engine map, gearing and brakes
(the balance of longitudinal.py run backwards); the diagnosis then gets only the log and the nominal
bike file and must recover the parameter. A log whose drive channels do not follow the bike file at all
has no balance (no candidate). The simulated laps of the real truth plant are in test_disc_simulated.py
(slow).
"""
from __future__ import annotations

import numpy as np
import pytest

from observer.discovery.context import build_context
from observer.discovery.longitudinal import LongitudinalSettings, balance, model_for, road_speed
from observer.discovery.pipeline import diagnose_logs
from observer.discovery.settings import load_settings
from observer.discovery.signals import lowpass, pulse_compensated_speed

from .synth import make_lap_log

CAUSES = ["aero_drag", "headwind", "mass_offset", "road_grade"]


def with_drive_line(log, cda_scale=1.0, added_kg=0.0):
    """Overwrite rpm, gear, throttle and brakes so the bike (CdA x cda_scale, mass + added_kg) rides the
    log's front-wheel speed profile: F = m a + drag needs T_e = F R_r / (eta N_g) + I_c N_g a_r / R_r
    (4.7, Table 6.1) in the highest gear that keeps >= 9,000 rpm; the throttle inverts the 4.7 map by
    bisection; below the closed-throttle force the front brake makes up the rest (6.6.10)."""
    s = load_settings()
    md = model_for(LongitudinalSettings())
    fs = log.fs_hz
    t = log.t_s
    v = road_speed(log, s, md, LongitudinalSettings())               # the speed the balance reads
    a = np.gradient(v, t)
    w_r = v / s.nominal.wheel_radius_rear_m
    aw_r = a / s.nominal.wheel_radius_rear_m
    aw_f = a / s.nominal.wheel_radius_front_m
    m = md.mass_kg + added_kg
    # the wheels' torque arms: loaded radii at the nominal bike's load transfer (the balance's model)
    rf, rr = md.torque_arms_m(lowpass(a, 1.0, fs), 0.5 * md.rho_kgpm3 * md.cda_m2 * v * v)
    re_f, re_r = md.radius_front_m, md.radius_rear_m
    p, q, r0 = md.coast_pqr
    f_res = (0.5 * md.rho_kgpm3 * md.cda_m2 * cda_scale * v * v + md.mech_lin_nspm * v + md.mech_const_n
             - (md.inertia_front_kgm2 / re_f ** 2 + md.inertia_rear_kgm2 / re_r ** 2) * (p * v * v + q * v + r0))
    f_need = m * a + md.inertia_front_kgm2 * aw_f / rf + md.inertia_rear_kgm2 * aw_r / rr + f_res
    # gear: the highest with rpm >= 9000
    rpm_g = md.ratios[None, 1:] * w_r[:, None] * 60 / (2 * np.pi)
    ok = rpm_g >= 9000.0
    gear = np.where(ok.any(axis=1), ok.shape[1] - np.argmax(ok[:, ::-1], axis=1), 1)
    gear = np.round(np.convolve(gear, np.ones(801) / 801, mode="same"))   # no gear hunting
    n_g = md.ratios[gear.astype(int)]
    rpm = n_g * w_r * 60 / (2 * np.pi)
    t_need_pos = (f_need * rr + md.crank_inertia_kgm2 * n_g ** 2 * aw_r) / (md.efficiency * n_g)
    t_need_neg = (f_need * rr + md.crank_inertia_kgm2 * n_g ** 2 * aw_r) / n_g
    t_closed = md.engine_torque_nm(rpm, np.zeros_like(rpm))
    lo, hi = np.zeros_like(rpm), np.ones_like(rpm)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        up = md.engine_torque_nm(rpm, mid) < t_need_pos
        lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
    thr = np.where(t_need_neg <= t_closed, 0.0, 0.5 * (lo + hi))
    brake = np.where(t_need_neg < t_closed, (t_closed - t_need_neg) * n_g / rr * rf / md.brake_front_nm_per_bar, 0.0)
    cols = dict(log.columns)
    cols.update(rpm=rpm, gear=gear, throttle_pct=100 * thr, brake_front_bar=brake, brake_rear_bar=np.zeros_like(t))
    return type(log)(cols, source=log.source + f"+drive(cda x{cda_scale}, +{added_kg} kg)")


def run(log):
    return diagnose_logs([log], use_observer=False, causes=CAUSES).as_dict()


def test_balance_of_a_consistent_log_is_near_zero():
    log, _ = make_lap_log(4.0, seed=41)
    lc = build_context([with_drive_line(log)], load_settings()).logs[0]
    b = balance(lc, load_settings(), LongitudinalSettings.from_settings(load_settings()))
    assert b is not None and (b.ok & b.train).sum() > 800 and (b.ok & b.held).sum() > 800
    assert np.sqrt(np.mean(b.r[b.ok] ** 2)) < 0.1   # m/s^2, against ~1 m/s^2 of drag at 40 m/s


def test_clean_drive_line_is_clean():
    log, _ = make_lap_log(4.0, seed=42)
    d = run(with_drive_line(log))
    assert [f["cause"] for f in d["findings"] if f["cause"] in CAUSES] == []


def test_cda_scale_is_recovered():
    log, _ = make_lap_log(4.0, seed=43)
    d = run(with_drive_line(log, cda_scale=1.3))
    f = d["findings"][0]
    assert f["cause"] == "aero_drag", d["findings"]
    assert abs(f["parameters"]["scale"] - 1.3) <= 0.25 * 0.3
    assert f["gain"]["after"] < f["gain"]["before"] and f["gain"]["p_value"] <= 0.05


def test_mass_needs_drive():
    """The synthetic laps change speed inside the corners (|a| < 1.3 m/s^2 on the upright samples): no
    drive to weigh the bike with, so a planted 20 kg gives no mass candidate (the simulated 2-lap log with
    hard drive out of every corner does: test_disc_simulated, 15 kg -> 13.75 kg)."""
    log, _ = make_lap_log(4.0, seed=43)
    d = run(with_drive_line(log, added_kg=20.0))
    assert "mass_offset" not in [f["cause"] for f in d["findings"]]
    assert "mass_offset" not in [r["cause"] for r in d["rejected"]]


def test_log_without_a_matching_drive_line_has_no_balance():
    log, _ = make_lap_log(3.0, seed=44)      # synth's own rpm / throttle, not the bike file's map
    s = load_settings()
    lc = build_context([log], s).logs[0]
    assert balance(lc, s, LongitudinalSettings.from_settings(s)) is None


def test_torque_arms_are_the_loaded_radii():
    """Static: R0 - static load / C_z, the bike file's own static tyre deflections (reference_pose); under
    drive the rear arm shortens and the front lengthens (load transfer (m a + F_aero) h / L)."""
    from observer.config import config_path, load_yaml
    md = model_for(LongitudinalSettings())
    geo = load_yaml(config_path("bikes", "cbr600rr.yaml")).child("reference_pose")
    rf, rr = md.torque_arms_m(np.array([0.0, 4.5]), np.array([0.0, 300.0]))
    assert abs(md.unloaded_radius_m[0] - rf[0] - geo.number("tyre_defl_front_m")) < 2e-4
    assert abs(md.unloaded_radius_m[1] - rr[0] - geo.number("tyre_defl_rear_m")) < 2e-4
    assert rr[1] < rr[0] - 0.002 and rf[1] > rf[0] + 0.001
    assert rr[1] < md.radius_rear_m * 0.985     # ~2 % shorter than R_e under hard drive


def test_road_speed_follows_the_leaned_wheels_and_gps():
    """Wheels on their leaned rolling radii (as on the bike): the raw front wheel reads fast in corners;
    the leaned-radius, GPS-anchored road speed follows the true speed."""
    log, truth = make_lap_log(2.0, seed=45, leaned_wheels=True)
    s = load_settings()
    md = model_for(LongitudinalSettings())
    fs = log.fs_hz
    raw = lowpass(pulse_compensated_speed(log, s, "front"), 3.0, fs)
    sl = slice(int(5 * fs), log.n - int(5 * fs))
    v = truth["v"][sl]
    err_raw = np.sqrt(np.mean((raw[sl] - v) ** 2))
    for cfg in (LongitudinalSettings(gps_fuse_hz=0.0), LongitudinalSettings()):
        err = np.sqrt(np.mean((road_speed(log, s, md, cfg)[sl] - v) ** 2))
        assert err < 0.6 * err_raw, (cfg.gps_fuse_hz, err, err_raw)
