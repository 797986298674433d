"""The catalogue of hidden effects: things the real bike and logger do that the observer's nominal
model does not contain. Each acts where it physically acts.

    --effect NAME                      every parameter at its default
    --effect NAME:key=value,key=value  e.g. gyro_bias:axis=z,radps=0.01

Where they act
--------------
sensor  (implemented here and in firmware_sim/sensors/): transformations inside the sensor chain,
        collected in ``SensorModifications``:
        imu_engine_vibration, gyro_bias, channel_delay, stroke_sensor_offset
plant   (collected in ``PlantModifications``; the truth plant applies them to its parameter objects
        and force hooks): wheel_radius_error (rolling radius, hence the wheel angles and so the pulse
        timing), rider_lean, tyre_lateral_grip, mass_offset, aero_drag, brake_gain, headwind
track   road_grade: an elevation profile of the track file replaces the flat road (``apply_to_track``);
        the plant then sees gravity along the grade and the road normal.

``list_effects()`` is what ``motobs simulate --list-effects`` prints.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SENSOR_CHANNELS = ("rpm", "throttle_pct", "gear", "ax_mps2", "ay_mps2", "az_mps2", "wx_radps", "wy_radps",
                   "wz_radps", "wheel_front_radps", "wheel_rear_radps", "fork_mm", "rear_stroke_mm",
                   "steer_stroke_mm", "brake_front_bar", "brake_rear_bar", "shaft_rpm", "gps_lat_deg",
                   "gps_lon_deg", "gps_speed_mps")


class EffectError(ValueError):
    """An effect string is malformed or names an unknown effect/parameter, or a value is out of range."""


@dataclass(frozen=True)
class Param:
    name: str
    unit: str
    default: float | str
    meaning: str
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] = ()

    def describe(self) -> str:
        if self.choices:
            rng = f"one of {'|'.join(self.choices)}"
        elif isinstance(self.default, str):
            rng = "a name"
        else:
            rng = f"[{self.lo:g}, {self.hi:g}]"
        return f"{self.name}={self.default} ({self.unit}; {rng}): {self.meaning}"

    def parse(self, effect: str, text: str):
        if isinstance(self.default, str) and not self.choices:
            return text
        if self.choices:
            if text not in self.choices:
                raise EffectError(f"effect '{effect}': parameter '{self.name}' must be one of "
                                  f"{', '.join(self.choices)}, got '{text}'")
            return text
        try:
            value = float(text)
        except ValueError:
            raise EffectError(f"effect '{effect}': parameter '{self.name}' must be a number ({self.unit}), "
                              f"got '{text}'") from None
        self.check(effect, value)
        return value

    def check(self, effect: str, value):
        if self.choices or isinstance(self.default, str):
            return
        if not np.isfinite(value) or (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
            raise EffectError(f"effect '{effect}': parameter '{self.name}' = {value:g} {self.unit} is outside "
                              f"[{self.lo:g}, {self.hi:g}]")


@dataclass(frozen=True)
class EffectSpec:
    name: str
    acts_in: str          # 'sensor' | 'plant' | 'track'
    meaning: str
    params: tuple[Param, ...]
    # the definition's revision: bumped when what the effect does to the plant changes, so that cached logs
    # made with an earlier definition are not reused (tests/discovery/simlogs.SimSpec.key)
    revision: int = 1

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise EffectError(f"effect '{self.name}': unknown parameter '{name}' "
                          f"(parameters: {', '.join(p.name for p in self.params) or 'none'})")


@dataclass(frozen=True)
class Effect:
    spec: EffectSpec
    values: dict

    @property
    def name(self) -> str:
        return self.spec.name

    def __getitem__(self, key):
        return self.values[key]

    def to_string(self) -> str:
        if not self.values:
            return self.name
        return self.name + ":" + ",".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                                          for k, v in self.values.items())

    def to_json(self) -> dict:
        return {"name": self.name, "acts_in": self.spec.acts_in, "params": dict(self.values)}


_WHEEL = ("front", "rear")
CATALOGUE: dict[str, EffectSpec] = {s.name: s for s in (
    EffectSpec("imu_engine_vibration", "sensor",
               "IMU bracket vibration from the engine (4.6): lines at engine orders 0.5 and 1 whose amplitude "
               "follows rpm through a bracket resonance (the half order dominates near 12,670 rpm, Fig. 4.18), "
               "in the accelerometers (z worst, then y, 4.6 Fig. 4.16) and gyros y, z (omega_2, omega_3, 4.11); "
               "plus the low-frequency error at high rpm that notch filters do not remove (z reads low, y high)",
               (Param("amp_mps2", "m/s^2", 8.0, "0.5-order line amplitude on z at rpm_ref", 0.0, 60.0),
                Param("order1_ratio", "-", 0.3, "order-1 line amplitude / 0.5-order amplitude at rpm_ref", 0.0, 5.0),
                Param("rpm_exponent", "-", 4.0, "source amplitude grows as (rpm/rpm_ref)^p (2 = pure unbalance; "
                      "higher: the bad data was confined to high engine speed, 4.6)", 0.0, 8.0),
                Param("y_ratio", "-", 0.6, "y-axis accelerometer amplitude / z amplitude", 0.0, 5.0),
                Param("x_ratio", "-", 0.25, "x-axis accelerometer amplitude / z amplitude", 0.0, 5.0),
                Param("gyro_radps", "rad/s", 0.15, "0.5-order line amplitude on gyros y and z at rpm_ref", 0.0, 3.0),
                Param("gyro_x_ratio", "-", 0.1, "gyro x amplitude / gyro y, z amplitude (omega_1 nearly clean)", 0.0, 5.0),
                Param("rpm_ref", "rpm", 12670.0, "reference engine speed for the amplitudes (4.6)", 3000.0, 16000.0),
                Param("bracket_hz", "Hz", 105.0, "bracket resonance frequency (half order at rpm_ref = 105.6 Hz)", 20.0, 400.0),
                Param("bracket_zeta", "-", 0.08, "bracket resonance damping ratio", 0.005, 1.0),
                Param("lf_z_mps2", "m/s^2", -3.0, "low-frequency error on z at rpm_ref (grows with vibration^2)", -30.0, 30.0),
                Param("lf_y_mps2", "m/s^2", 2.0, "low-frequency error on y at rpm_ref", -30.0, 30.0),
                Param("lf_tau_s", "s", 0.4, "time constant of the low-frequency error", 0.01, 10.0))),
    EffectSpec("gyro_bias", "sensor", "constant rate-gyro bias on one axis (IMU axes, x fwd, y left, z up)",
               (Param("axis", "-", "z", "gyro axis", choices=("x", "y", "z")),
                Param("radps", "rad/s", 0.01, "bias added to the gyro reading", -0.5, 0.5))),
    EffectSpec("channel_delay", "sensor", "a channel's signal path is late by a fixed time (e.g. a filter "
               "or CAN transfer delay); the logged value at t is the sensor's value at t - delay",
               (Param("channel", "-", "gps_speed_mps", "measured-log column", choices=SENSOR_CHANNELS),
                Param("s", "s", 0.01, "delay", 0.0, 2.0))),
    EffectSpec("stroke_sensor_offset", "sensor", "a stroke sensor zeroed wrongly or its bracket slipped: the "
               "channel reads this much more than the true stroke",
               (Param("channel", "-", "fork_mm", "stroke channel", choices=("fork_mm", "rear_stroke_mm", "steer_stroke_mm")),
                Param("mm", "mm", 2.0, "offset added to the reading", -30.0, 30.0))),
    EffectSpec("wheel_radius_error", "plant", "the wheel's true rolling radius differs from nominal (wear, "
               "pressure): the wheel spins at v / (scale r) so the pulse timing changes with it",
               (Param("wheel", "-", "rear", "wheel", choices=_WHEEL),
                Param("scale", "-", 0.99, "true rolling radius / nominal", 0.8, 1.2))),
    EffectSpec("road_grade", "track", "the road is not flat: an elevation profile of the track file "
               "(gravity along the grade, crests and dips load and unload the suspension, 7.3.2)",
               (Param("profile", "-", "nutts_8m", "profile name in the track's elevation_profiles"),
                Param("scale", "-", 1.0, "multiplier on the heights", 0.0, 5.0))),
    EffectSpec("rider_lean", "plant", "the rider hangs off: main-frame CoM lateral offset towards the inside "
               "of the turn proportional to roll (4.6, eq. 4.11)",
               # +-0.1 m/rad: 0.087 m of the main frame's CoM at 50 deg, what a 75 kg rider hanging
               # 0.25 m off moves it (219.6 kg frame + rider); at 0.15 the lap rider's roll overshot to
               # 59 deg in the last bend and the front let go (seed 5, measured)
               (Param("m_per_rad", "m/rad", 0.08, "CoM offset (towards the inside) per rad of roll", -0.1, 0.1),)),
    EffectSpec("tyre_lateral_grip", "plant", "a tyre's lateral grip differs: its whole lateral force "
               "characteristic is scaled, Fy(alpha, gamma, Fz) x scale at every slip and camber (friction LMUY, "
               "cornering stiffness LKY and camber stiffness LKYC x scale; the camber shift PVY3, PVY4 / scale "
               "because MF 6.2 4.E28 carries LKYC x LMUY): same shape, same slip at the peak",
               (Param("wheel", "-", "rear", "tyre", choices=_WHEEL),
                # 0.8 .. 1.3 (session 3, Fy x s definition; every end rides 2 laps at seeds 5 and 6): at 0.7 the
                # front lets go in the 17 m hairpin at 59 deg of lean (seed 5: front slip 20 deg at 431 m) before
                # the lap rider feels a warning slide (control.GripFeel); rear 0.75 slid the rear out in the
                # first bend (seed 6, 261 m); above 1.3 a grippier front lets him carry more lean and brake
                # harder than it can hold: 1.4 slid the front at 53 deg (seed 5), 1.5 stood the bike on its
                # front wheel at 307 m (seed 6)
                Param("scale", "-", 0.9, "multiplier on the tyre's lateral force (friction, slip and camber "
                      "stiffness)", 0.8, 1.3)),
               revision=2),
    EffectSpec("mass_offset", "plant", "extra mass on the main frame (fuel, ballast, a heavier rider)",
               # -30 kg: a light rider, no fuel; +40 kg: a heavy rider and a full tank. A 100 kg pillion
               # is not raced: the lap rider stoppied (forward, high) or slid the rear (behind, low) at T1
               (Param("kg", "kg", 10.0, "added mass", -30.0, 40.0),
                # positions on the main frame: tail to headstock, seat to tank top, within the bodywork
                Param("x_m", "m", 0.6, "position x (reference pose, rear contact origin, fwd)", -0.2, 1.4),
                Param("y_m", "m", 0.0, "position y (left)", -0.15, 0.15),
                Param("z_m", "m", 0.8, "position z (up)", 0.3, 1.2))),
    EffectSpec("aero_drag", "plant", "drag area CdA differs from the coast-down value (rider posture, fairing)",
               (Param("scale", "-", 1.1, "multiplier on CdA (thesis 0.4078 m^2)", 0.3, 3.0),)),
    EffectSpec("brake_gain", "plant", "brake torque per bar differs (pad friction, disc temperature)",
               (Param("wheel", "-", "front", "wheel", choices=_WHEEL),
                Param("scale", "-", 0.9, "multiplier on brake torque per bar", 0.3, 2.0))),
    EffectSpec("headwind", "plant", "steady wind: the air moves relative to the ground (aero forces use the "
               "air-relative velocity)",
               (Param("mps", "m/s", 3.0, "wind speed; positive = blowing against the start/finish straight's direction", -20.0, 20.0),
                Param("from_deg", "deg", 0.0, "wind direction relative to a pure headwind on the start/finish straight, "
                      "positive counter-clockwise", -180.0, 180.0))),
)}


def parse_effect(text: str) -> Effect:
    """Parse ``NAME`` or ``NAME:key=value,...``; raises EffectError naming what is wrong."""
    if not isinstance(text, str) or not text.strip():
        raise EffectError("empty effect string (expected NAME or NAME:key=value,...)")
    name, _, rest = text.strip().partition(":")
    name = name.strip()
    if name not in CATALOGUE:
        raise EffectError(f"unknown effect '{name}' (effects: {', '.join(CATALOGUE)}; "
                          f"see motobs simulate --list-effects)")
    spec = CATALOGUE[name]
    values = {p.name: p.default for p in spec.params}
    if rest.strip() == "" and ":" in text:
        raise EffectError(f"effect '{name}': nothing after ':' (expected key=value,...)")
    seen = set()
    if rest.strip():
        for item in rest.split(","):
            key, eq, val = item.partition("=")
            key, val = key.strip(), val.strip()
            if not eq or not key or not val:
                raise EffectError(f"effect '{name}': '{item.strip()}' is not key=value")
            if key in seen:
                raise EffectError(f"effect '{name}': parameter '{key}' given twice")
            seen.add(key)
            values[key] = spec.param(key).parse(name, val)
    return Effect(spec, values)


def parse_effects(texts) -> list[Effect]:
    return [parse_effect(t) for t in (texts or [])]


def list_effects() -> str:
    lines = []
    for spec in CATALOGUE.values():
        lines.append(f"{spec.name}  [{spec.acts_in}]")
        lines.append(f"    {spec.meaning}")
        for p in spec.params:
            lines.append(f"    {p.describe()}")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


# ---------------------------------------------------------------------------------------------
# Where effects act
# ---------------------------------------------------------------------------------------------
@dataclass
class VibrationParams:
    amp_mps2: float
    order1_ratio: float
    rpm_exponent: float
    y_ratio: float
    x_ratio: float
    gyro_radps: float
    gyro_x_ratio: float
    rpm_ref: float
    bracket_hz: float
    bracket_zeta: float
    lf_z_mps2: float
    lf_y_mps2: float
    lf_tau_s: float


@dataclass
class SensorModifications:
    """Sensor-side effects, consumed by firmware_sim.sensors.SensorSuite."""

    gyro_bias_radps: np.ndarray = field(default_factory=lambda: np.zeros(3))
    vibration: VibrationParams | None = None
    channel_delay_s: dict[str, float] = field(default_factory=dict)
    stroke_offset_mm: dict[str, float] = field(default_factory=dict)


def lateral_grip_scaling(scale: float) -> dict[str, float]:
    """MF 6.2 parameter multipliers that scale a tyre's lateral force by ``scale`` at every (alpha, gamma, Fz,
    kappa): Fy' = scale Fy (pure and combined slip), with the characteristic's shape unchanged.

    In the pure-slip Fy0 (4.E19-4.E30, appendix A.2) Dy = mu_y Fz (mu_y ~ LMUY), Kya ~ LKY, Kyg0 ~ LKYC
    and the camber shift SVyg = Fz (PVY3 + PVY4 dfz) gamma LKYC LMUY (4.E28). With LMUY, LKY, LKYC x s
    the shape terms By = Kya/(Cy Dy) and SHy = (Kyg0 gamma - SVyg)/Kya (4.E27) stay the same and
    Dy x s, but SVyg would go x s^2 (two scalings that MF means to be used one at a time); PVY3, PVY4 / s
    keep it at x s, so Fy0 x s exactly. Combined slip: G_yk has no scaling and SVyk ~ mu_y (x s). Scaling
    LMUY, LKY alone (the session-2 definition) moved the camber force the wrong way on the camber-dominated
    tuned D211 front (SHy grows as LKY falls: MORE force at zero slip for a "grip" of 0.9).
    Also scaled by it, as a tyre with less lateral force has: Mz's residual torque (Dr ~ LMUY) and the
    Fy-proportional terms of Mz and Mx; the relaxation length sigma_y = Kya / C_y (x s). Fx is unchanged."""
    s = float(scale)
    if not s > 0.0:
        raise EffectError(f"tyre_lateral_grip: scale must be > 0 (got {scale})")
    return {"LMUY": s, "LKY": s, "LKYC": s, "PVY3": 1.0 / s, "PVY4": 1.0 / s}


@dataclass
class PlantModifications:
    """Plant-side effects, to be applied by the truth plant to its parameters and force hooks:

    rolling_radius_scale[wheel]  multiply that tyre's effective rolling radius (the plant's kinematics of
                                 the wheel: omega = v_x / (scale r_eff)); truth wheel angles follow
    rider_lean_m_per_rad         main-frame A CoM lateral offset A_y = -k q9 (ISO y left: towards the
                                 inside of the turn for either sign of roll; 4.6 eq. 4.11)
    tyre_scaling[wheel]          MF 6.2 parameters to multiply (lateral_grip_scaling(s): Fy x s exactly)
    added_masses                 list of (kg, [x, y, z] m in the reference pose) point masses on frame A
    cda_scale                    multiplier on the aerodynamic drag area (and lift: same dynamic pressure)
    brake_gain[wheel]            multiplier on brake torque per bar
    wind_enu_mps                 (east, north) wind velocity; aero forces use v_air = v_bike - wind
    """

    rolling_radius_scale: dict[str, float] = field(default_factory=lambda: {"front": 1.0, "rear": 1.0})
    rider_lean_m_per_rad: float = 0.0
    tyre_scaling: dict[str, dict[str, float]] = field(
        default_factory=lambda: {"front": lateral_grip_scaling(1.0), "rear": lateral_grip_scaling(1.0)})
    added_masses: list[tuple[float, tuple[float, float, float]]] = field(default_factory=list)
    cda_scale: float = 1.0
    brake_gain: dict[str, float] = field(default_factory=lambda: {"front": 1.0, "rear": 1.0})
    wind_enu_mps: tuple[float, float] = (0.0, 0.0)

    @property
    def is_nominal(self) -> bool:
        return self == PlantModifications()


def sensor_modifications(effects: list[Effect]) -> SensorModifications:
    mods = SensorModifications()
    axis = {"x": 0, "y": 1, "z": 2}
    for e in effects:
        if e.name == "gyro_bias":
            mods.gyro_bias_radps[axis[e["axis"]]] += e["radps"]
        elif e.name == "imu_engine_vibration":
            mods.vibration = VibrationParams(**{k: float(v) for k, v in e.values.items()})
        elif e.name == "channel_delay":
            mods.channel_delay_s[e["channel"]] = mods.channel_delay_s.get(e["channel"], 0.0) + e["s"]
        elif e.name == "stroke_sensor_offset":
            mods.stroke_offset_mm[e["channel"]] = mods.stroke_offset_mm.get(e["channel"], 0.0) + e["mm"]
    return mods


def plant_modifications(effects: list[Effect], start_heading_rad: float = 0.0) -> PlantModifications:
    """Collect plant-side effects. ``start_heading_rad``: the track's heading at the start/finish line
    (ENU, CCW from east), which defines the headwind direction."""
    mods = PlantModifications()
    for e in effects:
        if e.name == "wheel_radius_error":
            mods.rolling_radius_scale[e["wheel"]] *= e["scale"]
        elif e.name == "rider_lean":
            mods.rider_lean_m_per_rad += e["m_per_rad"]
        elif e.name == "tyre_lateral_grip":
            for k, f in lateral_grip_scaling(e["scale"]).items():
                mods.tyre_scaling[e["wheel"]][k] *= f
        elif e.name == "mass_offset":
            mods.added_masses.append((e["kg"], (e["x_m"], e["y_m"], e["z_m"])))
        elif e.name == "aero_drag":
            mods.cda_scale *= e["scale"]
        elif e.name == "brake_gain":
            mods.brake_gain[e["wheel"]] *= e["scale"]
        elif e.name == "headwind":
            # the air moves against the start heading (rotated by from_deg): v_wind = -mps * dir
            d = start_heading_rad + np.radians(e["from_deg"])
            w = (-e["mps"] * np.cos(d), -e["mps"] * np.sin(d))
            mods.wind_enu_mps = (mods.wind_enu_mps[0] + w[0], mods.wind_enu_mps[1] + w[1])
    return mods


def apply_to_track(track, effects: list[Effect]):
    """The track as the plant rides it: road_grade swaps in an elevation profile."""
    grades = [e for e in effects if e.name == "road_grade"]
    if len(grades) > 1:
        raise EffectError("effect 'road_grade' given more than once")
    if not grades:
        return track
    e = grades[0]
    try:
        return track.with_elevation(e["profile"], e["scale"])
    except ValueError as exc:
        raise EffectError(f"effect 'road_grade': {exc}") from None
