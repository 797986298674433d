"""Static state of the CBR600RR parameter set: mass, CoM, wheel loads, sag, pitch (issue 5 item 2).

Tolerances: total mass 270 kg +- 0.01 (thesis 4.5.5); static front share 49.5 % +- 1.5 % (the header of
cbr600rr.yaml derives 49-50 % from thesis Table 4.8); the reference pose must be the static equilibrium
of the springs it is given with: fork sag within 0.5 mm, swing-arm within 1 mm at the axle, frame pitch
within 0.05 deg, tyre deflections within 1 % of load / stiffness. The Sharp 2004 set the scaling starts
from must rebuild to its published 249.2 kg and 1172.6 / 1272.2 N.
"""
import importlib.util
import math

import numpy as np
import pytest

from observer.config import repo_root
from observer.model.params import load_bike

G = 9.81


def sharp_tool():
    spec = importlib.util.spec_from_file_location("sharp2004_layout", repo_root() / "tools" / "sharp2004_layout.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_sharp_layout_rebuild():
    lay = sharp_tool().layout()
    print(f"Sharp 2004: {lay['total_mass_kg']:.2f} kg, loads {lay['static_load_front_n']:.1f} / "
          f"{lay['static_load_rear_n']:.1f} N, wheelbase {lay['wheelbase_m']:.4f} m")
    assert lay["total_mass_kg"] == pytest.approx(249.2, abs=0.05)
    assert lay["static_load_front_n"] == pytest.approx(1172.57, abs=0.5)
    assert lay["static_load_rear_n"] == pytest.approx(1272.19, abs=0.5)
    assert lay["wheelbase_m"] == pytest.approx(1.41, abs=1e-3)
    assert lay["front_axle_height_m"] == pytest.approx(lay["tyre_radius_front_m"], abs=1e-4)
    assert lay["rear_axle_height_m"] == pytest.approx(lay["tyre_radius_rear_m"], abs=1e-4)
    assert lay["rear_axle_from_swingarm_chain_m"] < 1e-6
    assert lay["caster_deg"] == pytest.approx(24.0, abs=0.01)


def static_state(cbr_node):
    bodies = cbr_node.child("bodies")
    geo = cbr_node.child("geometry")
    m, mx, mz = 0.0, 0.0, 0.0
    for key in bodies.keys():
        b = bodies.child(key)
        mass = b.number("mass_kg")
        if "com" in b:
            c = b.array("com")
            x, z = c[0], c[-1]
        else:
            c = geo.array("rear_axle" if key == "rear_wheel_D" else "front_axle")
            x, z = c[0], c[-1]
        m += mass
        mx += mass * x
        mz += mass * z
    wheelbase = geo.array("front_axle")[0]
    x_g, z_g = mx / m, mz / m
    n_f = m * G * x_g / wheelbase
    return m, x_g, z_g, wheelbase, n_f, m * G - n_f


def test_mass_com_and_wheel_loads(cbr_node, cbr_path):
    m, x_g, z_g, w, n_f, n_r = static_state(cbr_node)
    print(f"CBR600RR: {m:.2f} kg, CoM x {x_g:.4f} m, h {z_g:.4f} m, wheelbase {w:.3f} m, "
          f"loads {n_f:.1f} / {n_r:.1f} N ({100 * n_f / (m * G):.1f} % front)")
    assert m == pytest.approx(270.0, abs=0.01)
    assert n_f / (m * G) == pytest.approx(0.495, abs=0.015)
    assert 0.50 < z_g < 0.62
    bp = load_bike(cbr_path)
    assert bp.total_mass_kg == pytest.approx(m)
    assert bp.q3_ref * bp.front.vertical_stiffness_npm == pytest.approx(n_f, rel=0.01)
    assert bp.q4_ref * bp.rear.vertical_stiffness_npm == pytest.approx(n_r, rel=0.01)
    assert bp.front.tir.exists() and bp.rear.tir.exists()


def test_sag_and_pitch_at_the_static_loads(cbr_node, cbr_path, bike):
    m, x_g, z_g, w, n_f, n_r = static_state(cbr_node)
    bp = load_bike(cbr_path)
    bodies = cbr_node.child("bodies")
    eps = math.radians(cbr_node.child("geometry").number("caster_deg"))
    g_mass = lambda k: bodies.child(k).number("mass_kg")
    # front: sprung load along the slide
    axial = (n_f - (g_mass("front_wheel_G") + g_mass("fork_lower_C")) * G) * math.cos(eps)
    sag_f = bike.front.spring.stroke_for_force_m(axial)
    sag_f_ref = bike.front.spring.travel_m - bp.q1_ref
    # rear: moment balance of swing-arm + wheel about the pivot (module docstrings give the signs)
    geo = cbr_node.child("geometry")
    P = geo.array("swingarm_pivot_P")
    b_com = bodies.child("swingarm_B").array("com")
    t_static = P[0] * (n_r - g_mass("rear_wheel_D") * G) - (P[0] - b_com[0]) * g_mass("swingarm_B") * G
    lo, hi = bike.rear.q2_full_bump_rad, bike.rear.q2_full_extension_rad
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if bike.rear.swingarm_torque_nm(mid, 0.0) > t_static:
            lo = mid
        else:
            hi = mid
    q2_eq = 0.5 * (lo + hi)
    L = bike.swingarm_length_m
    sag_r = L * (math.sin(bike.rear.q2_full_extension_rad) - math.sin(q2_eq))
    dz_front = (sag_f_ref - sag_f) * math.cos(eps)           # frame height change at the front axle
    dz_rear = L * (math.sin(q2_eq) - math.sin(bike.q2_ref_rad))
    pitch_deg = math.degrees(math.atan2(dz_rear - dz_front, w))   # + = nose down
    print(f"static sag: fork {sag_f * 1e3:.2f} mm (reference {sag_f_ref * 1e3:.2f}), rear wheel "
          f"{sag_r * 1e3:.2f} mm at q2 = {q2_eq:.5f} rad (reference {bike.q2_ref_rad:.5f}), "
          f"shock {float(bike.rear.shock_stroke_m(q2_eq)) * 1e3:.2f} mm, pitch {pitch_deg:+.4f} deg")
    assert sag_f == pytest.approx(sag_f_ref, abs=5e-4)
    assert L * abs(q2_eq - bike.q2_ref_rad) < 1e-3
    assert abs(pitch_deg) < 0.05
    assert 0.025 < sag_f < 0.045 and 0.020 < sag_r < 0.040       # race rider sag


def test_travel_stops_are_steppable_at_800_hz(bike, cbr_node):
    dt = 1.0 / 800.0
    bodies = cbr_node.child("bodies")
    m_front = bodies.child("front_wheel_G").number("mass_kg") + bodies.child("fork_lower_C").number("mass_kg")
    m_rear = bodies.child("rear_wheel_D").number("mass_kg") + bodies.child("swingarm_B").number("mass_kg")
    w_f = math.sqrt(bike.front.spring.stop_rate_npm / m_front)
    lr = float(bike.rear.lever_ratio_at(bike.rear.q2_full_bump_rad))
    w_r = math.sqrt(bike.rear.spring.stop_rate_npm * lr * lr / m_rear)
    print(f"end-stop frequencies: front {w_f:.0f} rad/s, rear {w_r:.0f} rad/s; w dt = {w_f*dt:.2f}, {w_r*dt:.2f}")
    assert w_f * dt < 0.6 and w_r * dt < 0.6                   # RK4 is stable to w dt ~ 2.8


def test_full_model_is_in_equilibrium_at_the_reference_pose(cbr_path, bike):
    """The multibody core (observer.model.kane) with these forces, standing at the reference pose:
    every acceleration must be near zero. This checks the force signs against the model's conventions
    (Ffork extends q1, Tsay increases q2) as well as the preloads. Tolerance 0.1 m/s^2 (1 % of g) on
    the suspension and tyre coordinates (u2 at the axle)."""
    from observer.model import kane
    bp = load_bike(cbr_path)
    q = bp.q_reference()
    u = np.zeros(11)
    tyre = np.zeros(10)
    tyre[2] = bp.front.vertical_stiffness_npm * q[2]
    tyre[5] = bp.rear.vertical_stiffness_npm * q[3]
    ui, _ = bike.u_in(q, u, bike.driver(gear=0, clutch=0.0), tyre)
    ud = kane.udot(q, u, ui, bp)
    print("du/dt at the reference pose:", np.round(ud, 4))
    assert abs(ud[0]) < 0.1 and abs(ud[1]) * bike.swingarm_length_m < 0.1
    assert abs(ud[2]) < 0.1 and abs(ud[3]) < 0.1
    assert np.all(np.abs(ud[4:]) < 0.2)
    # and a displaced fork comes back: compress by 10 mm -> the fork accelerates towards extension
    q2 = q.copy()
    q2[0] -= 0.010
    ui2, _ = bike.u_in(q2, u, bike.driver(gear=0, clutch=0.0), tyre)
    assert kane.udot(q2, u, ui2, bp)[0] > 1.0
