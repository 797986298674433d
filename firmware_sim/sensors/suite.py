"""The whole logger: every sensor model, from the plant's truth signals (1600 Hz) to the 800 Hz
measured-log columns of configs/channels.yaml.

Logger ticks: the k-th 800 Hz sample is stamped at truth time t[2k+1], the later of the two IMU
samples it averages (6.6.4); the analogue channels are sampled at that instant (6.5.1); the pulse
channels report the period of the last two edges before it; GPS and the calculated gear hold.

Noise: one independent stream per sensor (streams.sensor_rng), keyed by the sensor's name.

Effects acting here (firmware_sim.effects.SensorModifications):
- imu_engine_vibration, gyro_bias: inside the IMU chain (before saturation and quantisation);
- stroke_sensor_offset: added to the potentiometer's physical position (before the ADC);
- channel_delay: the channel's sensor sees the truth ``s`` seconds late (the truth is re-sampled at
  t - s, the first sample held); only that column is replaced, with the same noise realisation.
"""
from __future__ import annotations

from dataclasses import replace, fields
from pathlib import Path

import numpy as np

from observer.config import ConfigNode, config_path, load_yaml
from firmware_sim.drivetrain import Drivetrain, load_drivetrain
from firmware_sim.effects import SensorModifications
from firmware_sim.geodesy import GeoOrigin
from firmware_sim.sensors.adc import AdcChannel
from firmware_sim.sensors.gps import GearAssistant, Gps
from firmware_sim.sensors.imu import Imu
from firmware_sim.sensors.pulses import pulse_sensor_from_config
from firmware_sim.sensors.streams import sensor_rng
from firmware_sim.sensors.strokes import ForkGeometry, RearStrokeGeometry, SteeringDamperGeometry
from firmware_sim.sensors.truth import TruthSignals

RPM_PER_RADPS = 60.0 / (2.0 * np.pi)


def load_sensor_config(path: str | Path | None = None) -> ConfigNode:
    return load_yaml(Path(path) if path else config_path("sensors.yaml"))


def bike_geometry(bike_path: str | Path | None = None) -> dict:
    """Sensor-relevant geometry from the bike file, so the sensors and the plant share one source:
    IMU mount (geometry.imu), fork top-out q1 (front_suspension.spring.travel_m: q1 is the extension from
    fully compressed), swing-arm angle at full extension (rear_suspension.q2_full_extension_rad) and the
    rear stroke sensor's A/B/C (rear_suspension.stroke_sensor). Keys absent from the bike file (or no
    file) fall back to configs/sensors.yaml."""
    path = Path(bike_path) if bike_path else config_path("bikes", "cbr600rr.yaml")
    if not path.exists():
        return {}
    node = load_yaml(path)
    out: dict = {"source": str(path)}
    geo = node.child("geometry", default={})
    if "imu" in geo:
        out["imu_mount_a_m"] = geo.array("imu", shape=(3,))
    fs = node.child("front_suspension", default={}).child("spring", default={})
    if "travel_m" in fs:
        out["q1_topout_m"] = fs.number("travel_m", gt=0)
    rs = node.child("rear_suspension", default={})
    if "q2_full_extension_rad" in rs:
        out["q2_topout_rad"] = rs.number("q2_full_extension_rad")
    ss = rs.child("stroke_sensor", default={})
    if all(k in ss for k in ("a_mm", "b_mm", "c_mm")):
        out["rear_abc_mm"] = tuple(ss.number(k, gt=0) for k in ("a_mm", "b_mm", "c_mm"))
    return out


class SensorSuite:
    """``measure(truth) -> {column: array}`` with ``t_s`` and every channel of channels.yaml."""

    def __init__(self, origin: GeoOrigin, seed: int = 0, mods: SensorModifications | None = None,
                 config: ConfigNode | None = None, drivetrain: Drivetrain | None = None,
                 bike_path: str | Path | None = None):
        self.cfg = config or load_sensor_config()
        self.origin = origin
        self.seed = int(seed)
        self.mods = mods or SensorModifications()
        self.drivetrain = drivetrain or load_drivetrain()
        self.truth_rate = self.cfg.child("logger").number("truth_rate_hz", gt=0)
        self.base_rate = self.cfg.child("logger").number("base_rate_hz", gt=0)
        if abs(self.truth_rate - 2 * self.base_rate) > 1e-9:
            raise self.cfg.child("logger").error("truth_rate_hz", "twice base_rate_hz (IMU 1600 -> 800 Hz)",
                                                 self.truth_rate)
        adc = self.cfg.child("adc")
        self.bits = adc.integer("bits", ge=8, le=24)
        self.noise_digits = adc.number("noise_digits_rms", ge=0)
        f, r, s = self.cfg.child("fork"), self.cfg.child("rear"), self.cfg.child("steering")
        bike = bike_geometry(bike_path)
        self.imu_mount = bike.get("imu_mount_a_m", self.cfg.child("imu").array("mount_a_m", shape=(3,)))
        self.fork_geom = ForkGeometry(bike.get("q1_topout_m", f.number("q1_topout_m", gt=0)))
        abc = bike.get("rear_abc_mm", (r.number("a_mm", gt=0), r.number("b_mm", gt=0), r.number("c_mm", gt=0)))
        self.rear_geom = RearStrokeGeometry(*abc, bike.get("q2_topout_rad", r.number("q2_topout_rad")))
        self.bike_source = bike.get("source", "")
        self.steer_geom = SteeringDamperGeometry(s.number("arm_radius_mm", gt=0), s.number("damper_length_mm", gt=0))

    def _adc(self, section: str, full_scale_key: str = "full_scale_mm") -> AdcChannel:
        node = self.cfg.child(section)
        zero = node.number("raw_at_zero_mm", ge=0) if "raw_at_zero_mm" in node else None
        return AdcChannel(node.number(full_scale_key, gt=0), self.bits, self.noise_digits, zero, 0.0)

    # -- the chain ----------------------------------------------------------------------------
    def measure(self, truth: TruthSignals) -> dict[str, np.ndarray]:
        truth.validate(self.truth_rate)
        out = self._measure_all(truth)
        for channel, delay in self.mods.channel_delay_s.items():
            if delay > 0:
                out[channel] = self._measure_all(delayed(truth, delay))[channel]
        return out

    def _measure_all(self, truth: TruthSignals) -> dict[str, np.ndarray]:
        n_out = truth.n // 2
        j = 2 * np.arange(n_out) + 1                 # truth index of each logger tick
        tick = truth.t_s[j]
        out: dict[str, np.ndarray] = {"t_s": tick}
        rng = lambda name: sensor_rng(self.seed, name)

        imu = Imu(self.cfg.child("imu"), rng("imu_accel"), rng("imu_gyro"), self.mods.gyro_bias_radps,
                  self.mods.vibration, mount_a_m=self.imu_mount)
        out.update({k: v[:n_out] for k, v in imu.measure(truth).items()})

        for col, section, angle, scale in (
                ("wheel_front_radps", "wheel_front", truth.wheel_front_rad, 1.0),
                ("wheel_rear_radps", "wheel_rear", truth.wheel_rear_rad, 1.0),
                ("rpm", "engine_speed", truth.crank_rad, RPM_PER_RADPS),
                ("shaft_rpm", "output_shaft", self._shaft_angle(truth), RPM_PER_RADPS)):
            sensor = pulse_sensor_from_config(self.cfg.child(section), rng(section))
            out[col] = scale * sensor.measure(truth.t_s, angle, tick)

        thr = self.cfg.child("throttle")
        d0, d1 = thr.number("digits_closed", ge=0), thr.number("digits_open", gt=0)
        adc = AdcChannel(float((1 << self.bits) - 1), self.bits, self.noise_digits)   # 1 digit per unit
        digits = adc.digits(d0 + np.clip(truth.throttle[j], 0, 1) * (d1 - d0), rng("throttle"))
        lo, hi = d0 - 3 * self.noise_digits, d1 + 3 * self.noise_digits   # auto-calibration sweep (6.6.2)
        out["throttle_pct"] = (digits - lo) * 100.0 / (hi - lo)

        offs = self.mods.stroke_offset_mm
        fork = self._adc("fork")
        out["fork_mm"] = fork.measure(fork.raw_at_zero + self.fork_geom.stroke_mm(truth.fork_extension_m[j])
                                      + offs.get("fork_mm", 0.0), rng("fork"))
        rear = self._adc("rear")
        out["rear_stroke_mm"] = rear.measure(rear.raw_at_zero + self.rear_geom.stroke_mm(truth.swingarm_rad[j])
                                             + offs.get("rear_stroke_mm", 0.0), rng("rear_stroke"))
        steer = self._adc("steering")
        out["steer_stroke_mm"] = steer.measure(steer.raw_at_zero + self.steer_geom.stroke_mm(truth.steer_rad[j])
                                               + offs.get("steer_stroke_mm", 0.0), rng("steer_stroke"))
        for col, section, sig in (("brake_front_bar", "brake_front", truth.brake_front_bar),
                                  ("brake_rear_bar", "brake_rear", truth.brake_rear_bar)):
            ch = self._adc(section, "full_scale_bar")
            out[col] = ch.measure(np.maximum(sig[j], 0.0), rng(section))

        gps = Gps(self.cfg.child("gps"), self.origin, rng("gps"))
        out.update(gps.measure(truth, tick))
        assistant = GearAssistant(self.cfg.child("gear_assistant"), self.drivetrain)
        out["gear"] = assistant.calculate(out["rpm"], out["gps_speed_mps"])
        return out

    def _shaft_angle(self, truth: TruthSignals) -> np.ndarray:
        if truth.output_shaft_rad is not None:
            return truth.output_shaft_rad
        return truth.wheel_rear_rad * self.drivetrain.final_ratio


def delayed(truth: TruthSignals, delay_s: float) -> TruthSignals:
    """The truth as a sensor sees it ``delay_s`` late: every signal re-sampled at t - delay (held at the
    start); the time base itself is unchanged."""
    t = truth.t_s
    tq = t - delay_s
    kw = {}
    for f in fields(truth):
        v = getattr(truth, f.name)
        if f.name in ("t_s", "ref_point_a_m", "position_point_a_m") or v is None:
            continue
        if v.ndim == 2:
            kw[f.name] = np.column_stack([np.interp(tq, t, v[:, i]) for i in range(v.shape[1])])
        elif f.name == "gear":
            kw[f.name] = v[np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 1)]
        else:
            kw[f.name] = np.interp(tq, t, v)
    return replace(truth, **kw)
