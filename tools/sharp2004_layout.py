#!/usr/bin/env python3
"""Rebuild the global layout of the Sharp 2004 GSX-R1000 data set from its MBSim joint chain.

Source: ../shared/reference/sharp2004_gsxr1000_tumftm.txt (TUMFTM/motorcycle_model data sheets, after
Sharp, Evangelou & Limebeer 2004). Positions in that file are MBSim local frames relative to joints
(reference README); the chain, as Motorcycle.mbsx of that model builds it:

* Frame body: its kinematic frame ``point_for_kin`` sits at the roll-axis origin, the road plane at
  z0_I_Road = -0.4724 m below it; ``point_for_kin`` is given relative to the frame's own mass centre
  (so the frame CoM is at -point_for_kin); every other frame point (CG_lower_body, steering_head,
  axis_swingarm, wheel_axis_rear, ...) is relative to point_for_kin, in frame axes (x forward, z up).
* Rider: lower body at CG_lower_body; the upper body hangs from a joint at the lower body's CoM whose
  frame is turned 30 deg about y; ``joint_rider`` is that joint relative to the upper body's CoM in the
  upper body's (turned) axes, so CoM_upper = CG_lower_body - Ry(30 deg) joint_rider. Its inertia tensor
  is given in the frame MTM_Trafo, a further 30 deg about y.
* Steering head frame turned by caster_angle about y; the fork points (CG_upper_fork, fork_joint,
  joint_fork, Wheel_Center) are each given in a "horizontal" frame (the caster turned back), i.e. in
  frame axes: CoM_upper_fork = steering_head + CG_upper_fork; fork joint = CoM_upper_fork + fork_joint;
  CoM_lower_fork = fork joint - joint_fork; front wheel centre = CoM_lower_fork + Wheel_Center. The fork
  bodies' inertia tensors are in the caster-turned axes.
* Swing-arm: its CoM is at axis_swingarm - frame_axis (frame_axis is the pivot relative to the
  swing-arm CoM); wheel centres carry the wheels.

Checks (reference README): total 249.2 kg, static loads ~1172.6 N front / 1272.2 N rear (MBSim preloads
FzPreload_FW/RW), wheelbase x_Frame_C + |wheel_axis_rear x| = 1.41 m, wheel centres at r_FW, r_RW above
the road.

    python tools/sharp2004_layout.py [--json OUT.json]

prints the layout in the bike-YAML convention (ISO, origin at the rear contact, x forward, z up) and the
lumped bodies of the 11-DOF model (A = frame + rider, B, C, F, D, G), which configs/bikes/cbr600rr.yaml
scales to the CBR600RR (see that file's comments).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

G = 9.81                 # the MBSim model's gravity (FzPreload_FW + FzPreload_RW = 249.2 kg * 9.81)
CASTER_RAD = -0.4189     # Motorcycle.mbsx caster_angle (rotation about y; steering axis top back)
RIDER_JOINT_DEG = 30.0   # Motorcycle.mbsx joint_upper_body / MTM_Trafo: aboutY 30 degree

DEFAULT_FILE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "sharp2004_gsxr1000_tumftm.txt"


def parse(path: Path) -> dict:
    """{(group, body, name): [values...]} from the sheet dump ('name | v | v | v' lines)."""
    data: dict = {}
    group = body = sheet = ""
    for raw in path.read_text().splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith("=== sheet"):
            sheet = line.split("sheet", 1)[1].strip()
            group = body = ""
            continue
        if line.startswith("Group_"):
            group, body = line, ""
            continue
        parts = [p.strip() for p in line.split("|")]
        if parts[0] == "void":
            body = parts[1]
            continue
        vals = []
        for p in parts[1:]:
            try:
                vals.append(float(p))
            except ValueError:
                pass
        if vals:
            data[(sheet, group, body, parts[0])] = vals
    return data


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def tensor(v: list[float]) -> np.ndarray:
    return np.array(v, dtype=float).reshape(3, 3)


def layout(path: Path = DEFAULT_FILE) -> dict:
    d = parse(path)

    def geo(group, body, name):
        v = d[("Geometry", group, body, name)]
        return np.array(v, dtype=float)

    def mass(group, name):
        return d[("Mass-Inertia", group, "", name)][0]

    def inert(group, name):
        return tensor(d[("Mass-Inertia", group, "", name)])

    F = "Group_Frame"
    z_road = geo(F, "", "z0_I_Road")[2]
    pfk = geo(F, "Frame", "point_for_kin")
    frame_com = -pfk
    rear_axle = geo(F, "Frame", "wheel_axis_rear")
    pivot = geo(F, "Frame", "axis_swingarm")
    head = geo(F, "Frame", "steering_head")
    lower = geo(F, "Frame", "CG_lower_body")
    joint = geo(F, "upper_body", "joint_rider")
    upper = lower - ry(math.radians(RIDER_JOINT_DEG)) @ joint
    FF = "Group_Front_fork"
    uf_com = head + geo(FF, "Steering_axis", "CG_upper_fork")
    fork_joint = uf_com + geo(FF, "upper_fork", "fork_joint")
    lf_com = fork_joint - geo(FF, "lower_fork", "joint_fork")
    front_axle = lf_com + geo(FF, "lower_fork", "Wheel_Center")
    SA = "Group_swingarm"
    sa_com = pivot - geo(SA, "swingarm", "frame_axis")
    rear_axle_sa = sa_com + geo(SA, "swingarm", "wheel_axis_rear")
    r_fw = d[("Geometry", "Group_Front_wheel", "Front_wheel", "r_FW")][0]
    r_rw = d[("Geometry", "Group_Rear_wheel", "Rear_wheel", "r_RW")][0]
    rc_fw = d[("Geometry", "Group_Front_wheel", "Front_wheel", "rc_FW")][0]
    rc_rw = d[("Geometry", "Group_Rear_wheel", "Rear_wheel", "rc_RW")][0]

    # to the bike-YAML convention: origin at the rear contact (below the rear axle on the road)
    origin = np.array([rear_axle[0], 0.0, z_road])

    def X(p):
        return [float(p[0] - origin[0]), float(p[2] - origin[2])]

    r_up = ry(math.radians(2 * RIDER_JOINT_DEG))
    r_fork = ry(CASTER_RAD)
    bodies = {
        "frame": (mass(F, "m_Frame"), frame_com, inert(F, "T_Frame")),
        "rider_lower": (mass(F, "m_lower_body"), lower, inert(F, "T_lower_body")),
        "rider_upper": (mass(F, "m_upper_body"), upper, r_up @ inert(F, "T_upper_body") @ r_up.T),
        "upper_fork": (mass(FF, "m_upper_fork"), uf_com, r_fork @ inert(FF, "T_upper_fork") @ r_fork.T),
        "lower_fork": (mass(FF, "m_lower_fork"), lf_com, r_fork @ inert(FF, "T_lower_fork") @ r_fork.T),
        "front_wheel": (mass("Group_Front_wheel", "m_FW"), front_axle, inert("Group_Front_wheel", "T_FW")),
        "swingarm": (mass(SA, "m_swingarm"), sa_com, inert(SA, "T_swingarm")),
        "rear_wheel": (mass("Group_Rear_wheel", "m_RW"), rear_axle, inert("Group_Rear_wheel", "T_RW")),
    }
    m_tot = sum(b[0] for b in bodies.values())
    com = sum(b[0] * b[1] for b in bodies.values()) / m_tot
    wheelbase = float(front_axle[0] - rear_axle[0])
    x_g = float(com[0] - origin[0])
    n_front = m_tot * G * x_g / wheelbase
    # model body A = frame + rider (rider joints locked), inertia about A's CoM (parallel axes)
    parts = [bodies[k] for k in ("frame", "rider_lower", "rider_upper")]
    m_a = sum(p[0] for p in parts)
    c_a = sum(p[0] * p[1] for p in parts) / m_a
    i_a = np.zeros((3, 3))
    for m, c, i in parts:
        r = c - c_a
        i_a += i + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    # steering geometry
    e_axis = np.array([-math.sin(-CASTER_RAD), 0.0, math.cos(-CASTER_RAD)])   # up along the axis
    t_ground = (z_road - head[2]) / e_axis[2]
    axis_ground_x = head[0] + t_ground * e_axis[0]
    trail = float(axis_ground_x - front_axle[0])
    to_axle = front_axle - head
    offset = float(np.linalg.norm(to_axle - np.dot(to_axle, e_axis) * e_axis))
    sa = rear_axle - pivot
    return {
        "source": str(path),
        "total_mass_kg": m_tot,
        "com_x_from_rear_contact_m": x_g,
        "com_height_m": float(com[2] - origin[2]),
        "wheelbase_m": wheelbase,
        "static_load_front_n": n_front,
        "static_load_rear_n": m_tot * G - n_front,
        "front_share": n_front / (m_tot * G),
        "caster_deg": math.degrees(-CASTER_RAD),
        "trail_m": trail,
        "fork_offset_m": offset,
        "swingarm_length_m": float(np.hypot(sa[0], sa[2])),
        "swingarm_angle_rad": float(math.atan2(-sa[2], -sa[0])),
        "rear_axle_from_swingarm_chain_m": float(np.linalg.norm(rear_axle_sa - rear_axle)),
        "front_axle_height_m": float(front_axle[2] - z_road),
        "rear_axle_height_m": float(rear_axle[2] - z_road),
        "tyre_radius_front_m": r_fw, "tyre_radius_rear_m": r_rw,
        "crown_radius_front_m": rc_fw, "crown_radius_rear_m": rc_rw,
        "points": {"pivot_P": X(pivot), "rear_axle": X(rear_axle), "front_axle": X(front_axle),
                   "steering_head": X(head)},
        "bodies": {k: {"mass_kg": m, "com": X(c), "inertia": i.round(5).tolist()}
                   for k, (m, c, i) in bodies.items()},
        "model_bodies": {
            "main_frame_A": {"mass_kg": m_a, "com": X(c_a), "inertia": i_a.round(5).tolist()},
            "swingarm_B": {"mass_kg": bodies["swingarm"][0], "com": X(sa_com),
                           "inertia": bodies["swingarm"][2].tolist()},
            "fork_lower_C": {"mass_kg": bodies["lower_fork"][0], "com": X(lf_com),
                             "inertia": bodies["lower_fork"][2].round(5).tolist()},
            "steering_F": {"mass_kg": bodies["upper_fork"][0], "com": X(uf_com),
                           "inertia": bodies["upper_fork"][2].round(5).tolist()},
        },
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--file", type=Path, default=DEFAULT_FILE)
    ap.add_argument("--json", metavar="OUT.json")
    args = ap.parse_args(argv)
    lay = layout(args.file)
    print(f"Sharp 2004 GSX-R1000 set: {lay['source']}")
    print(f"  total mass        {lay['total_mass_kg']:.2f} kg   (reference 249.2)")
    print(f"  wheelbase         {lay['wheelbase_m']:.4f} m")
    print(f"  CoM               x {lay['com_x_from_rear_contact_m']:.4f} m from rear contact, "
          f"height {lay['com_height_m']:.4f} m")
    print(f"  static loads      front {lay['static_load_front_n']:.1f} N, rear {lay['static_load_rear_n']:.1f} N"
          f"   (reference 1172.6 / 1272.2)")
    print(f"  caster {lay['caster_deg']:.2f} deg, trail {lay['trail_m']*1e3:.1f} mm, "
          f"fork offset {lay['fork_offset_m']*1e3:.1f} mm")
    print(f"  swing-arm         {lay['swingarm_length_m']:.4f} m at q2 = {lay['swingarm_angle_rad']:.4f} rad")
    print(f"  axle heights      front {lay['front_axle_height_m']:.4f} (r_FW {lay['tyre_radius_front_m']}), "
          f"rear {lay['rear_axle_height_m']:.4f} (r_RW {lay['tyre_radius_rear_m']})")
    print("  bodies (ISO, origin rear contact):")
    for k, b in lay["bodies"].items():
        print(f"    {k:12s} {b['mass_kg']:8.3f} kg  com [{b['com'][0]:.4f}, {b['com'][1]:.4f}]")
    print("  model bodies:")
    for k, b in lay["model_bodies"].items():
        i = np.array(b["inertia"])
        print(f"    {k:13s} {b['mass_kg']:8.3f} kg  com [{b['com'][0]:.4f}, {b['com'][1]:.4f}]  "
              f"ixx {i[0,0]:.4f} iyy {i[1,1]:.4f} izz {i[2,2]:.4f} ixz {i[0,2]:.4f}")
    if args.json:
        Path(args.json).write_text(json.dumps(lay, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
