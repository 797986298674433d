"""Settings of `motobs diagnose`: nominal values and thresholds from configs/discovery/diagnose.yaml.

Every field is read through observer.config, so a bad value names the file and the key path.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from observer.config import ConfigNode, config_path, load_yaml

DEFAULT_PATH = ("discovery", "diagnose.yaml")


@dataclass(frozen=True)
class Nominal:
    gravity_mps2: float
    wheel_radius_front_m: float
    wheel_radius_rear_m: float
    wheel_pulses_front: int
    wheel_pulses_rear: int
    crank_teeth: int
    shaft_teeth: int
    pulse_lag_periods: float
    mass_kg: float
    wheel_inertia_front_kgm2: float
    wheel_inertia_rear_kgm2: float
    air_density_kgpm3: float
    cda_m2: float
    mech_drag_n: float
    mech_drag_n_per_mps: float
    steer_stroke_straight_mm: float
    gps_latency_s: float
    imu_internal_rate_hz: float

    def radius(self, wheel: str) -> float:
        return self.wheel_radius_front_m if wheel == "front" else self.wheel_radius_rear_m

    def pulses(self, wheel: str) -> int:
        return self.wheel_pulses_front if wheel == "front" else self.wheel_pulses_rear

    @property
    def effective_mass_kg(self) -> float:
        """Translational mass plus the wheels' rotational inertia seen at the road, m + I/R^2 (4.5.5:
        the tyre shear force F = Ks I a is this term)."""
        return (self.mass_kg + self.wheel_inertia_front_kgm2 / self.wheel_radius_front_m ** 2
                + self.wheel_inertia_rear_kgm2 / self.wheel_radius_rear_m ** 2)


@dataclass(frozen=True)
class Segments:
    straight_yaw_rate_radps: float
    straight_min_s: float
    straight_min_speed_mps: float
    steady_max_ax_mps2: float
    brake_off_bar: float
    coast_throttle_pct: float
    coast_min_s: float
    delay_min_rate_activity_per_s: float


@dataclass(frozen=True)
class Practical:
    gyro_bias_radps: float
    wheel_radius_scale: float
    delay_s: float
    stroke_offset_mm: float
    stroke_offset_observer_mm: float
    cda_scale: float
    headwind_mps: float
    order_snr: float
    order_coverage: float


@dataclass(frozen=True)
class Decision:
    min_confidence: float
    max_p_value: float
    min_relative_gain: float
    n_boot: int
    split: str
    sectors_if_fewer_laps: int


@dataclass(frozen=True)
class Settings:
    nominal: Nominal
    segments: Segments
    practical: Practical
    decision: Decision
    source: str
    observer_refits: tuple[str, ...] = ("tyre_lateral_grip", "brake_gain", "rider_lean", "aero_drag", "headwind",
                                        "mass_offset")


def _numbers(node: ConfigNode, cls, ints=(), given: dict | None = None):
    vals = dict(given or {})
    for f in cls.__dataclass_fields__:
        if f not in vals:
            vals[f] = node.integer(f, ge=0) if f in ints else node.number(f)
    return cls(**vals)


def mf_effective_radius_m(tir_name: str, fz_n: float, speed_mps: float = 30.0) -> float:
    """MF 6.2 effective rolling radius Re of a configs/tyres file at load fz, straight ahead, free rolling."""
    from observer.tyre.mf62 import mf62_steady
    from observer.tyre.params import load_tir
    p = load_tir(config_path("tyres", tir_name))
    return float(mf62_steady(p, fz_n, 0.0, 0.0, 0.0, speed_mps)["re"])


def _radii(node: ConfigNode) -> dict:
    out = {}
    w = node.number("mass_kg", gt=0) * node.number("gravity_mps2", gt=0)
    for wheel in ("front", "rear"):
        key = f"wheel_radius_{wheel}_m"
        raw = node.raw(key)
        if raw == "mf_effective":
            f = node.number("front_load_fraction", gt=0, lt=1)
            fz = w * (f if wheel == "front" else 1 - f)
            out[key] = mf_effective_radius_m(node.string(f"tyre_{wheel}"), fz)
        else:
            out[key] = node.number(key, gt=0)
    return out


def load_settings(path: str | Path | None = None) -> Settings:
    p = Path(path) if path else config_path(*DEFAULT_PATH)
    root = load_yaml(p)
    nn = root.child("nominal")
    nominal = _numbers(nn, Nominal, ints=("wheel_pulses_front", "wheel_pulses_rear", "crank_teeth", "shaft_teeth"),
                       given=_radii(nn))
    segments = _numbers(root.child("segments"), Segments)
    practical = _numbers(root.child("practical"), Practical)
    d = root.child("decision")
    decision = Decision(d.number("min_confidence", gt=0, le=1), d.number("max_p_value", gt=0, le=1),
                        d.number("min_relative_gain", ge=0), d.integer("n_boot", ge=100),
                        d.string("split", choices=("alternate", "first_k")), d.integer("sectors_if_fewer_laps", ge=1))
    refits = Settings.observer_refits
    if "observer_refits" in root:
        raw = root.raw("observer_refits")
        if not isinstance(raw, list) or not all(isinstance(x, str) for x in raw):
            raise root.error("observer_refits", "a list of cause names", raw)
        refits = tuple(raw)
    return Settings(nominal, segments, practical, decision, str(p), refits)
