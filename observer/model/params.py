"""BikeParams: the parameter object every runtime form of the multibody model works on.

Loaded from a bike YAML (schema: configs/bikes/README.md). The loader converts reference-pose points
(ISO axes, rear contact point at the origin, main frame pitch mu = 0) into the body-fixed vectors of the
generated kinematics (tools/gen_eom.py, PARAM_NAMES) and the body inertias into their carrier frames:

    A: main frame (origin at the swing-arm pivot P), B: swing-arm (B = A Ry(-q2)),
    F: steering assembly and C: fork lower (F axes = A axes at steer 0), D, G: wheels (axisymmetric).

q2 is the angle of the line P -> rear axle below the main-frame x axis (positive = axle below the
pivot), q1 the fork extension from full compression (Q) along the slide direction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from observer.config import ConfigError, ConfigNode, load_yaml
from observer.model.generated.kinematics_gen import PARAM_NAMES

# Tyre-profile coefficients per wheel, in the generated layout's order (tools/gen_eom.py PROFILE_KEYS).
PROFILE_KEYS = tuple(n[:-2] for n in PARAM_NAMES if n.endswith("_r"))

# Mass-bearing bodies, in the order of the arrays in BikeParams (and observer/model/kane.py).
BODY_NAMES = ("A", "B", "C", "F", "D", "G")
BODY_KEYS = ("main_frame_A", "swingarm_B", "fork_lower_C", "steering_F", "rear_wheel_D", "front_wheel_G")
FORCE_SECTIONS = ("front_suspension", "rear_suspension", "drivetrain", "engine", "brakes", "aero", "rider")
PI = dict(zip(PARAM_NAMES, range(len(PARAM_NAMES))))


@dataclass
class TyreGeometry:
    radius_m: float
    crown_radius_m: float
    vertical_stiffness_npm: float
    vertical_damping_nspm: float
    linear: dict            # linear_tyre parameters (per-load stiffnesses, relaxation length)
    tir: Path | None
    contact_profile: str    # "torus" (radius, crown radius) or "tir" (.tir [MC_PROFILE], 5.5)
    profile: np.ndarray     # PROFILE_KEYS coefficients of the contact point y(gamma), z(gamma)

    @property
    def upright_radius_m(self) -> float:
        """Unloaded wheel-centre height above the contact, upright: z(0)."""
        return float(self.profile[7] + self.profile[8])


@dataclass
class BikeParams:
    name: str
    file: str
    p: np.ndarray                    # generated-kinematics parameter vector (PARAM_NAMES)
    mass: np.ndarray                 # (6,) kg, BODY_NAMES order
    inertia: np.ndarray              # (6,3,3) kg m^2 about CoM in the carrier frame (A,B,F,F,B,F)
    gravity_mps2: float
    q1_ref: float
    q2_ref: float
    q3_ref: float
    q4_ref: float
    r_imu_A: np.ndarray              # IMU point relative to P, A axes
    r_aero_A: np.ndarray             # aero centre R relative to P, A axes
    front: TyreGeometry
    rear: TyreGeometry
    locked: tuple[int, ...] = ()     # q-numbers locked by the analysis tools
    sections: dict = field(default_factory=dict)   # raw ConfigNodes owned by the force modules
    points_ref: dict = field(default_factory=dict)  # reference-pose points (ISO, m) for reports

    @property
    def swingarm_length_m(self) -> float:
        return float(self.p[PI["L_sa"]])

    @property
    def total_mass_kg(self) -> float:
        return float(self.mass.sum())

    def q_reference(self) -> np.ndarray:
        """Coordinates q1..q11 of the reference pose (upright, at the origin, heading +x)."""
        q = np.zeros(11)
        q[0], q[1], q[2], q[3] = self.q1_ref, self.q2_ref, self.q3_ref, self.q4_ref
        return q


def _point(node: ConfigNode, key: str) -> np.ndarray:
    arr = node.array(key, ndim=1)
    if arr.shape == (2,):
        return np.array([arr[0], 0.0, arr[1]])
    if arr.shape == (3,):
        return arr
    raise node.error(key, "[x, z] or [x, y, z] in metres", arr.tolist())


def _inertia(node: ConfigNode) -> np.ndarray:
    i = node.child("inertia")
    ixx, iyy, izz = (i.number(k, ge=0.0) for k in ("ixx", "iyy", "izz"))
    ixz = i.number("ixz")
    ixy, iyz = i.number("ixy", 0.0), i.number("iyz", 0.0)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _ry(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _tyre(node: ConfigNode) -> TyreGeometry:
    lin = node.child("linear", {})
    linear = {k: lin.number(k, ge=0.0) for k in ("cornering_stiffness_per_rad", "camber_stiffness_per_rad",
                                                 "longitudinal_stiffness", "relaxation_length_m")
              if k in lin}
    radius = node.number("radius_m", gt=0.0)
    rc = node.number("crown_radius_m", ge=0.0)
    if rc >= radius:
        raise node.error("crown_radius_m", f"a crown radius smaller than radius_m ({radius})", rc)
    tir = node.path_value("tir") if "tir" in node else None
    kind = node.string("contact_profile", "tir" if tir is not None else "torus", choices=("torus", "tir"))
    prof = np.zeros(len(PROFILE_KEYS))
    if kind == "torus":
        prof[PROFILE_KEYS.index("bs")] = -rc
        prof[PROFILE_KEYS.index("c4")] = radius - rc
        prof[PROFILE_KEYS.index("cc")] = rc
    else:
        if tir is None:
            raise node.error("contact_profile", "a 'tir' file when contact_profile is tir")
        from observer.tyre.profile import TyreProfile
        tp = TyreProfile.from_tir(tir)
        prof[0:3] = tp.b
        prof[4:8] = tp.c
    return TyreGeometry(
        radius_m=radius, crown_radius_m=rc,
        vertical_stiffness_npm=node.number("vertical_stiffness_npm", gt=0.0),
        vertical_damping_nspm=node.number("vertical_damping_nspm", ge=0.0),
        linear=linear, tir=tir, contact_profile=kind, profile=prof,
    )


def swingarm_length_and_angle(geo: ConfigNode) -> tuple[float, float]:
    """(L_sa pivot P -> rear axle D in m, q2 at the reference pose in rad) from a bike file's geometry
    section; q2 > 0 with the axle below the pivot line (layout.py). Used by the model and the force
    modules, so both read the swing-arm the same way."""
    Pp, Dp = _point(geo, "swingarm_pivot_P"), _point(geo, "rear_axle")
    dPD = Dp - Pp
    L_sa = float(math.hypot(dPD[0], dPD[2]))
    if L_sa < 1e-3 or abs(dPD[1]) > 1e-9:
        raise geo.error("rear_axle", "a point in the centre plane away from the swing-arm pivot", Dp.tolist())
    if dPD[0] >= 0:
        raise geo.error("rear_axle", "a rear axle behind the swing-arm pivot", Dp.tolist())
    return L_sa, math.atan2(-dPD[2], -dPD[0])      # axle below the pivot line -> positive


def load_bike(path: str | Path) -> BikeParams:
    """Read a bike YAML into BikeParams; errors name the file and key."""
    root = load_yaml(path)
    return bike_from_node(root)


def bike_from_node(root: ConfigNode) -> BikeParams:
    geo = root.child("geometry")
    Pp = _point(geo, "swingarm_pivot_P")
    Dp = _point(geo, "rear_axle")
    Hp = _point(geo, "steering_axis_point_H")
    Gp = _point(geo, "front_axle")
    eps = math.radians(geo.number("caster_deg", gt=-45.0, lt=60.0))
    e_axis = np.array([-math.sin(eps), 0.0, math.cos(eps)])
    Qp = _point(geo, "front_axle_travel_limit_Q") if "front_axle_travel_limit_Q" in geo else Gp.copy()
    if "fork_slide_direction" in geo:
        s = _point(geo, "fork_slide_direction")
        if np.linalg.norm(s) < 1e-9:
            raise geo.error("fork_slide_direction", "a non-zero direction")
        s = s / np.linalg.norm(s)
        if s[2] < 0:
            s = -s
    else:
        s = e_axis.copy()
    q1_ref = float(np.dot(Qp - Gp, s))
    if q1_ref < -1e-9:
        raise geo.error("front_axle_travel_limit_Q", "a point above the front axle along the fork slide",
                        Qp.tolist())
    off = (Qp - Gp) - q1_ref * s
    if np.linalg.norm(off) > 1e-4:
        raise geo.error("front_axle_travel_limit_Q", "a point on the fork slide line through the front axle "
                        f"(off by {np.linalg.norm(off)*1e3:.2f} mm)", Qp.tolist())
    L_sa, q2_ref = swingarm_length_and_angle(geo)

    # Tyres and the reference pose: the rear axle must sit where the tyre geometry puts it.
    tyres = root.child("tyres")
    front, rear = _tyre(tyres.child("front")), _tyre(tyres.child("rear"))
    pose = root.child("reference_pose", {})
    q3_ref = pose.number("tyre_defl_front_m", 0.0, ge=0.0)
    q4_ref = pose.number("tyre_defl_rear_m", 0.0, ge=0.0)
    h_rear = rear.upright_radius_m - q4_ref
    if abs(Dp[2] - h_rear) > 2e-3 or abs(Dp[0]) > 2e-3:
        raise geo.error("rear_axle", f"the rear wheel centre above the rear contact at the origin, "
                        f"height z(0) - deflection = {h_rear:.4f} m ({rear.contact_profile} profile)",
                        Dp.tolist())

    bodies = root.child("bodies")
    mass = np.zeros(6)
    inertia = np.zeros((6, 3, 3))
    coms = {}
    for i, (name, key) in enumerate(zip(BODY_NAMES, BODY_KEYS)):
        b = bodies.child(key)
        mass[i] = b.number("mass_kg", ge=0.0)
        if name in ("D", "G"):
            ispin = b.number("spin_inertia_kgm2", ge=0.0)
            idiam = b.number("diametral_inertia_kgm2", ge=0.0)
            inertia[i] = np.diag([idiam, ispin, idiam])
        else:
            coms[name] = _point(b, "com")
            inertia[i] = _inertia(b)
            if np.any(np.linalg.eigvalsh(inertia[i]) < -1e-12):
                raise b.error("inertia", "a positive semi-definite inertia tensor")
    # Carrier-frame vectors (reference pose: A = identity, B = Ry(-q2_ref), F = identity).
    RB_ref = _ry(-q2_ref)
    inertia[1] = RB_ref.T @ inertia[1] @ RB_ref
    p = np.zeros(len(PARAM_NAMES))

    def put(prefix, v):
        for a, c in zip("xyz", v):
            p[PI[f"{prefix}_{a}"]] = c

    for k, key in enumerate(PROFILE_KEYS):
        p[PI[f"{key}_r"]] = rear.profile[k]
        p[PI[f"{key}_f"]] = front.profile[k]
    p[PI["L_sa"]], p[PI["eps"]], p[PI["q1_ref"]] = L_sa, eps, q1_ref
    put("H", Hp - Pp)
    put("QH", Qp - Hp)
    put("s", s)
    put("cA", coms["A"] - Pp)
    put("cB", RB_ref.T @ (coms["B"] - Pp))
    put("cC", coms["C"] - Hp)
    put("cF", coms["F"] - Hp)

    locked = tuple(int(v) for v in root.raw("locked_coordinates", []))
    if any(not 1 <= v <= 11 for v in locked):
        raise root.error("locked_coordinates", "q-numbers between 1 and 11", list(locked))
    env = root.child("environment")
    sections = {k: root.child(k) for k in FORCE_SECTIONS if k in root}
    bp = BikeParams(
        name=root.string("name"), file=root.file, p=p, mass=mass, inertia=inertia,
        gravity_mps2=env.number("gravity_mps2", gt=0.0),
        q1_ref=q1_ref, q2_ref=q2_ref, q3_ref=q3_ref, q4_ref=q4_ref,
        r_imu_A=_point(geo, "imu") - Pp, r_aero_A=_point(geo, "aero_centre_R") - Pp,
        front=front, rear=rear, locked=locked, sections=sections,
        points_ref={"P": Pp, "D": Dp, "H": Hp, "G": Gp, "Q": Qp, "steer_axis": e_axis, **coms},
    )
    return bp


__all__ = ["BikeParams", "TyreGeometry", "load_bike", "bike_from_node", "BODY_NAMES", "ConfigError"]
