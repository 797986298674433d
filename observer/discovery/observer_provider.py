"""The default innovation provider: the thesis observer (observer/estimator/thesis_observer.py, 4.11-4.13)
run offline over one measured log, with re-runs under changed physical parameters for the 5.4.1 refits.

``innovations_for_discovery(log_columns, config_path) -> Innovations`` (the hook of innovations.py):

* the observer's own innovations (fork, swing arm, gyros, wheel speeds, roll; ``innov_*`` columns, the
  same run as ``motobs estimate``) converted to the log's channels by ``innovations_from_estimate``;
* two prediction errors of channels the observer does not correct with (measured - predicted, log units):
    steer_stroke_mm   the observer's steer angle through the steering-damper geometry (6.6.9,
                      configs/sensors.yaml steering): stroke = sqrt(2 r^2 (1 - cos d) + 2 r D sin d + D^2) - D;
                      the thesis's steering-vs-roll error of Fig. 5.14 lives here;
    rear_stroke_mm    the observer's swing-arm angle q2 through the A/B/C sensor geometry (6.6.8);
* ``rerun({key: value})``: the same log through the observer with parameters changed in its packed
  constants (no rebuild; keys as the simulator's effect parameters):
    tyre_lateral_grip.<front|rear>.scale   that tyre's lateral force x scale: firmware_sim.effects.lateral_grip_scaling
    brake_gain.<front|rear>.scale          brake torque per bar of that wheel times scale
    aero_drag.scale                        CdA times scale (eq. 4.5)
    stroke_sensor_offset.<channel>.mm      the log's stroke reading minus mm (sensor-model correction)
    mass_offset.kg (+ .x_m, .z_m)          added main-frame mass in the observer's load-transfer terms
                                           (total mass ratio, CoM fraction and height); the scheduled
                                           model's mass matrix is not rebuilt (kept fixed: a first-order
                                           refit of the loads, stated in ARCHITECTURE.md)
  Other keys raise KeyError naming the supported ones.

The observer is built once per config file (start-up builds the scheduled model, ~2-10 s) and reused.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from observer.discovery.innovations import Innovations, innovations_from_estimate

#: keys rerun() accepts (see the module docstring)
SUPPORTED_KEYS = ("tyre_lateral_grip.front.scale", "tyre_lateral_grip.rear.scale", "brake_gain.front.scale",
                  "brake_gain.rear.scale", "aero_drag.scale", "mass_offset.kg", "mass_offset.x_m",
                  "mass_offset.z_m", "stroke_sensor_offset.fork_mm.mm", "stroke_sensor_offset.rear_stroke_mm.mm",
                  "stroke_sensor_offset.steer_stroke_mm.mm")
#: log-correction keys: the reading minus the value (a sensor-model correction, not a model parameter)
LOG_CORRECTIONS = {"stroke_sensor_offset.fork_mm.mm": "fork_mm",
                   "stroke_sensor_offset.rear_stroke_mm.mm": "rear_stroke_mm",
                   "stroke_sensor_offset.steer_stroke_mm.mm": "steer_stroke_mm"}


@lru_cache(maxsize=2)
def _observer(config_path: str | None):
    from observer.estimator.thesis_observer import ThesisObserver
    return ThesisObserver(config_path)


@lru_cache(maxsize=1)
def _stroke_geometry():
    """(steering arm radius r, damper length D) in mm from configs/sensors.yaml (6.6.9)."""
    from observer.config import config_path, load_yaml
    s = load_yaml(config_path("sensors.yaml")).child("steering")
    return s.number("arm_radius_mm", gt=0), s.number("damper_length_mm", gt=0)


def steer_stroke_from_steer_mm(steer_rad: np.ndarray) -> np.ndarray:
    """Steering-damper stroke (mm, + extends for steering left) from the steer angle, 6.6.9."""
    r, d = _stroke_geometry()
    s = np.asarray(steer_rad, float)
    return np.sqrt(2 * r * r * (1 - np.cos(s)) + 2 * r * d * np.sin(s) + d * d) - d


def _bike_file(core) -> str:
    from pathlib import Path
    from observer.config import config_path, load_yaml
    bike = load_yaml(core.config_file).child("thesis_observer").string("bike")
    return str(config_path(*Path(bike).parts))


def _segment(core, name: str) -> slice:
    from observer.estimator.thesis_observer import C_NAMES
    i = C_NAMES.index(name)
    return slice(int(core._off[i]), int(core._off[i + 1]))


def _changed_constants(core, params: dict) -> np.ndarray:
    """A copy of the observer's packed constants with ``params`` applied."""
    from observer.estimator.thesis_observer import PAR, combined_com
    from observer.forces.aero import CDA
    from observer.forces.assemble import M_BRK_F, M_BRK_R
    from observer.tyre.params import PARAM_NAMES
    from observer.config import load_yaml
    C = core._C.copy()
    unknown = sorted(set(params) - set(SUPPORTED_KEYS))
    if unknown:
        raise KeyError(f"observer rerun: unsupported parameter(s) {', '.join(unknown)}; "
                       f"supported: {', '.join(SUPPORTED_KEYS)}")
    for wheel, seg in (("front", "pv_f"), ("rear", "pv_r")):
        k = f"tyre_lateral_grip.{wheel}.scale"
        if k in params:
            from firmware_sim.effects import lateral_grip_scaling     # the simulator's own definition
            s = _segment(core, seg)
            for n, f in lateral_grip_scaling(float(params[k])).items():
                C[s.start + PARAM_NAMES.index(n)] *= f
    misc = _segment(core, "misc")
    for wheel, idx in (("front", M_BRK_F), ("rear", M_BRK_R)):
        k = f"brake_gain.{wheel}.scale"
        if k in params:
            C[misc.start + idx] *= float(params[k])
    if "aero_drag.scale" in params:
        C[_segment(core, "aero_p").start + CDA] *= float(params["aero_drag.scale"])
    if "mass_offset.kg" in params:
        kg = float(params["mass_offset.kg"])
        x = float(params.get("mass_offset.x_m", 0.6))
        z = float(params.get("mass_offset.z_m", 0.8))
        com_x, com_z, m_tot, m_a = combined_com(load_yaml(_bike_file(core)))
        wheelbase = com_x / core.par[PAR["com_frac"]]
        m_new = m_tot + kg
        par = _segment(core, "par")
        C[par.start + PAR["mass_ratio"]] = m_new / m_a
        C[par.start + PAR["com_frac"]] = (com_x * m_tot + x * kg) / m_new / wheelbase
        C[par.start + PAR["com_z"]] = (com_z * m_tot + z * kg) / m_new
    return C


def run_observer(log_columns: dict, config_path: str | None = None, params: dict | None = None) -> dict:
    """The observer's estimate columns over a log given as columns (ThesisObserver.run_log's rules:
    held slow channels fresh where they change, 800 Hz channels fresh where finite)."""
    core = _observer(config_path)
    C0 = core._C
    try:
        if params:
            core._C = _changed_constants(core, params)
        return core.run_log(log_columns)
    finally:
        core._C = C0


def _with_prediction_errors(inn: Innovations, log_columns: dict, est: dict, core) -> Innovations:
    """Add steer_stroke_mm and rear_stroke_mm prediction errors (module docstring)."""
    ok_t = np.isfinite(est["speed_mps"]) & (np.nan_to_num(est["speed_mps"]) > 3.0)
    if "steer_stroke_mm" in log_columns and "steer_rad" in est:
        pred = steer_stroke_from_steer_mm(est["steer_rad"])
        y = np.asarray(log_columns["steer_stroke_mm"], float)
        inn.nu["steer_stroke_mm"] = np.where(ok_t, y - pred, np.nan)
        inn.predicted["steer_stroke_mm"] = pred
    if "rear_stroke_mm" in log_columns and "swingarm_rad" in est:
        pred = np.asarray(core.forces.rear.sensor.sensor_mm_from_q2(np.nan_to_num(est["swingarm_rad"])), float)
        y = np.asarray(log_columns["rear_stroke_mm"], float)
        inn.nu["rear_stroke_mm"] = np.where(ok_t, y - pred, np.nan)
        inn.predicted["rear_stroke_mm"] = pred
    return inn


def innovations_for_discovery(log_columns: dict, config_path: str | None = None) -> Innovations:
    """The hook (module docstring): nominal run plus ``rerun``."""
    core = _observer(config_path)
    cols = {k: np.asarray(v, float) for k, v in log_columns.items()}

    def build(params: dict | None) -> Innovations:
        params = dict(params or {})
        c = dict(cols)
        for k, ch in LOG_CORRECTIONS.items():
            if k in params and ch in c:
                c[ch] = c[ch] - float(params.pop(k))
        est = run_observer(c, config_path, params)
        inn = innovations_from_estimate(c, est)
        return _with_prediction_errors(inn, c, est, core)

    inn = build(None)
    inn.rerun = lambda params: build(dict(params))
    return inn
