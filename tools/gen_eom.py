#!/usr/bin/env python3
"""Generate the closed-form kinematics of the 11-DOF motorcycle (thesis ch. 4) as numba code.

Route (chosen because a fully symbolic 11-DOF Kane derivation with a dependent pitch coordinate and
migrating contact points is slow and produces huge expressions): sympy derives, in closed form and in
the inertial frame N (ISO axes, z up),

* the position of every body's mass centre and key point as a function of the extended coordinates
  y = (q1, ..., q11, mu), mu = main-frame pitch (positive lifts the front, 4.4);
* the rotation matrices of the carrier frames A, B, F (body -> N);
* the Jacobians dp/dy (3 x 12) and the angular-velocity matrices W (omega = W(y) z, z = dy/dt);
* the velocity-dependent ("convective") accelerations a_c = d/dt(J(y)) z = sum_k d(J z)/dy_k z_k,
  and the same for the angular accelerations;
* the holonomic front-contact constraint g(y) = 0 (the front tyre contact point lies on the road,
  4.8.1 eq. 4.12 in vector form), its gradient g_y and the second-order term z^T g_yy z.

The runtime (observer/model/kane.py) solves g = 0 for mu by Newton, gets dmu/dq = -g_q/g_mu by the
implicit function theorem, forms partial velocities and partial angular velocities and evaluates
Kane's equations F_r + F*_r = 0 numerically (3.4, 4.10.2).

Frames (ISO; the thesis's frames of Table 4.4 with axes renamed 1->x, 3->-y, 2->z):
    M = Rz(q10)               yaw about the road normal
    D = M Rx(q9)              roll about the rear wheel's ground line (D: rear-wheel plane frame)
    A = D Ry(-mu)             main-frame pitch (mu > 0 nose up)
    B = A Ry(-q2)             swing-arm (q2 > 0 lowers the rear axle relative to the frame)
    F = A Ry(-eps) Rz(q11) Ry(eps)   steering assembly, rotation q11 about the steering axis
    wheels: D-wheel spins u6 about B's y, G-wheel spins u5 about F's y (relative to the carrier).

Tyre contact (thesis 5.5 profile, PROFILE_KEYS; a torus crown of radius rc is a special case and the
knife edge rc = 0): with a the wheel's axle unit vector in N, n = z, camber sin(gamma) = a.n, the wheel
frame z_W = (n - (a.n) a)/cos(gamma), the loaded contact point is
    S = c + (y(gamma) + q sin(gamma)) a - (z(gamma) - q cos(gamma)) z_W
(observer/tyre/profile.py loaded_contact), q the tyre deflection along the road normal (q3 front,
q4 rear). For the rear wheel this is inverted to place the wheel centre from the rear contact point
T = (q7, q8, 0), whose camber is the roll q9.

Usage: python tools/gen_eom.py [--out DIR]   (default observer/model/generated)
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

# Parameter vector layout (computed from the bike file by observer/model/params.py).
# Tyre profile per wheel (thesis 5.5, eqs. 5.18-5.19, plus exact torus terms): contact point in the
# wheel frame W (x heading, y axle, z in-plane up) of the unloaded tyre at camber g is (0, y(g), -z(g)),
#   y(g) = b1 g^5 + b2 g^3 + b3 g + bs sin g,    z(g) = c1 g^6 + c2 g^4 + c3 g^2 + c4 + cc cos g;
# a torus of wheel radius R and crown radius rc is bs = -rc, c4 = R - rc, cc = rc (others 0).
PROFILE_KEYS = ("b1", "b2", "b3", "bs", "c1", "c2", "c3", "c4", "cc")
PARAM_NAMES = tuple(f"{k}_r" for k in PROFILE_KEYS) + tuple(f"{k}_f" for k in PROFILE_KEYS) + (
    "L_sa",                                 # swing-arm length, pivot P to rear axle
    "eps",                                  # caster angle (steering axis tilt back from A's z)
    "H_x", "H_y", "H_z",                    # steering-axis point H relative to P, A axes
    "QH_x", "QH_y", "QH_z",                 # Q - H (front axle at full compression), A axes at steer 0
    "s_x", "s_y", "s_z",                    # fork slide unit vector (up the fork), A axes at steer 0
    "q1_ref",                               # fork extension in the reference pose
    "cA_x", "cA_y", "cA_z",                 # main-frame CoM relative to P, A axes
    "cB_x", "cB_y", "cB_z",                 # swing-arm CoM relative to P, B axes
    "cC_x", "cC_y", "cC_z",                 # fork-lower CoM relative to H at q1 = q1_ref, F axes
    "cF_x", "cF_y", "cF_z",                 # steering-assembly CoM relative to H, F axes
)
N_PARAM = len(PARAM_NAMES)

# Points whose position, Jacobian and convective acceleration are generated (order = array index).
POINT_NAMES = ("P", "A", "B", "C", "F", "D", "G", "S", "T")
# Angular velocities generated (order = array index).
ROT_NAMES = ("A", "B", "F", "D", "G")
# Rotation matrices generated (body -> N).
FRAME_NAMES = ("D", "A", "B", "F")


def rx(t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def derive():
    """Build every closed-form expression. Returns dict name -> sympy Matrix, and the symbols."""
    q = sp.symbols("q1:12", real=True)
    mu = sp.Symbol("mu", real=True)
    y = list(q) + [mu]
    z = list(sp.symbols("z1:13", real=True))       # z = dy/dt = (u1..u11, dmu/dt)
    p = dict(zip(PARAM_NAMES, sp.symbols(PARAM_NAMES, real=True)))
    q1, q2, q3, q4, q5, q6, q7, q8, q9, q10, q11 = q
    ex, ey, ez = sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0]), sp.Matrix([0, 0, 1])
    vec = lambda *names: sp.Matrix([p[n] for n in names])

    R_M = rz(q10)
    R_D = R_M * rx(q9)
    R_A = R_D * ry(-mu)
    R_B = R_A * ry(-q2)
    E = ry(-p["eps"])
    R_F = R_A * E * rz(q11) * E.T

    def profile(w, g, sg, cg_):
        b = lambda k: p[f"{k}_{w}"]
        y = b("b1") * g**5 + b("b2") * g**3 + b("b3") * g + b("bs") * sg
        z = b("c1") * g**6 + b("c2") * g**4 + b("c3") * g**2 + b("c4") + b("cc") * cg_
        return y, z

    # Rear wheel: centre placed from the rear contact point T; the rear camber is the roll q9.
    T = sp.Matrix([q7, q8, 0])
    d_up = R_D * ez                                    # wheel frame z: in-plane, perpendicular to axle
    d_ax = R_D * ey                                    # wheel frame y: the axle
    yr, zr = profile("r", q9, sp.sin(q9), sp.cos(q9))
    c_r = T - (yr + q4 * sp.sin(q9)) * d_ax + (zr - q4 * sp.cos(q9)) * d_up
    P = c_r + p["L_sa"] * (R_B * ex)                   # rear axle is at (-L_sa, 0, 0) in B from P
    H = P + R_A * vec("H_x", "H_y", "H_z")
    s_f = vec("s_x", "s_y", "s_z")
    c_f = H + R_F * (vec("QH_x", "QH_y", "QH_z") - q1 * s_f)
    com_A = P + R_A * vec("cA_x", "cA_y", "cA_z")
    com_B = P + R_B * vec("cB_x", "cB_y", "cB_z")
    com_C = H + R_F * (vec("cC_x", "cC_y", "cC_z") + (p["q1_ref"] - q1) * s_f)
    com_F = H + R_F * vec("cF_x", "cF_y", "cF_z")

    # Front contact point S (camber gamma1 = asin(axle . n), 4.4.3) and the constraint g = S_z = 0 (4.8.1).
    a_f = R_F * ey
    az = a_f[2]
    cg = sp.sqrt(1 - az**2)
    z_w = (ez - az * a_f) / cg
    yf, zf = profile("f", sp.asin(az), az, cg)
    S = c_f + (yf + q3 * az) * a_f - (zf - q3 * cg) * z_w
    g = S[2]

    points = {"P": P, "A": com_A, "B": com_B, "C": com_C, "F": com_F, "D": c_r, "G": c_f,
              "S": S, "T": T}

    # Angular velocities omega = W z.
    m_x = R_M * ex
    d_y = R_D * ey
    e_ax = R_A * E * ez
    f_y = R_F * ey
    zu = sp.Matrix(z)

    def wmat(cols):
        W = sp.zeros(3, 12)
        for k, col in cols.items():
            W[:, k] = col
        return W

    W_A = wmat({9: ez, 8: m_x, 11: -d_y})
    W_B = W_A + wmat({1: -d_y})
    W_F = W_A + wmat({10: e_ax})
    W_D = W_B + wmat({5: d_y})
    W_G = W_F + wmat({4: f_y})
    rots = {"A": W_A, "B": W_B, "F": W_F, "D": W_D, "G": W_G}
    frames = {"D": R_D, "A": R_A, "B": R_B, "F": R_F}
    return dict(y=y, z=z, p=p, points=points, rots=rots, frames=frames, g=g)


def convective(expr_vec, y, z):
    """d/dt(J z) at fixed z: sum_k d(J z)/dy_k z_k where J = d(expr)/dy."""
    J = expr_vec.jacobian(y)
    v = J * sp.Matrix(z)
    return J, v.jacobian(y) * sp.Matrix(z)


class _Printer(PythonCodePrinter):
    def _print_Symbol(self, expr):
        return str(expr)


def emit(d) -> str:
    y, z, p = d["y"], d["z"], d["p"]
    ysub = {s: sp.Symbol(f"y[{i}]") for i, s in enumerate(y)}
    zsub = {s: sp.Symbol(f"z[{i}]") for i, s in enumerate(z)}
    psub = {s: sp.Symbol(f"p[{i}]") for i, s in enumerate(p.values())}
    allsub = {**ysub, **zsub, **psub}
    printer = _Printer({"fully_qualified_modules": True, "standard": "python3"})

    def function(name, doc, args, outputs):
        """outputs: list of (target string, expr)."""
        exprs = [e for _, e in outputs]
        repl, red = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations=None, order="canonical")
        lines = ["", "", "@njit(cache=True)", f"def {name}({', '.join(args)}):", f'    """{doc}"""']
        for sym, e in repl:
            lines.append(f"    {sym} = {printer.doprint(e.xreplace(allsub))}")
        for (tgt, _), e in zip(outputs, red):
            lines.append(f"    {tgt} = {printer.doprint(e.xreplace(allsub))}")
        return lines

    out: list[str] = []
    # 1. constraint and its mu-derivative (Newton for mu)
    g = d["g"]
    gy = sp.Matrix([g]).jacobian(y)
    out += function("constraint_g", "Front-contact constraint: res[0] = g(y) = S_z (m), res[1:13] = dg/dy.",
                    ["y", "p", "res"], [("res[0]", g)] + [(f"res[{k + 1}]", gy[0, k]) for k in range(12)])
    # 2. kinematics: positions, Jacobians, convective accelerations, rotations, W, alpha_c, g_y, z'Hz
    outputs = []
    for i, name in enumerate(POINT_NAMES):
        pt = d["points"][name]
        J, ac = convective(pt, y, z)
        for a in range(3):
            outputs.append((f"pos[{i}, {a}]", pt[a]))
        for a in range(3):
            for k in range(12):
                outputs.append((f"jac[{i}, {a}, {k}]", J[a, k]))
        for a in range(3):
            outputs.append((f"acc[{i}, {a}]", ac[a]))
    for i, name in enumerate(ROT_NAMES):
        W = d["rots"][name]
        wz = W * sp.Matrix(z)
        alc = wz.jacobian(y) * sp.Matrix(z)
        for a in range(3):
            for k in range(12):
                outputs.append((f"wmat[{i}, {a}, {k}]", W[a, k]))
        for a in range(3):
            outputs.append((f"alc[{i}, {a}]", alc[a]))
    for i, name in enumerate(FRAME_NAMES):
        R = d["frames"][name]
        for a in range(3):
            for b in range(3):
                outputs.append((f"rot[{i}, {a}, {b}]", R[a, b]))
    for k in range(12):
        outputs.append((f"gy[{k}]", gy[0, k]))
    ggz = (gy * sp.Matrix(z)).jacobian(y) * sp.Matrix(z)
    outputs.append(("gy[12]", ggz[0]))
    out += function(
        "kinematics",
        "Closed-form kinematics at extended coordinates y (12) and rates z (12); see module docstring.",
        ["y", "z", "p", "pos", "jac", "acc", "wmat", "alc", "rot", "gy"], outputs)

    head = [
        '"""GENERATED by tools/gen_eom.py -- do not edit. Closed-form kinematics of the 11-DOF model.',
        "",
        "y = (q1..q11, mu) extended coordinates, z = dy/dt, p = parameter vector (PARAM_NAMES).",
        "kinematics() fills (preallocated float64 arrays):",
        f"  pos[{len(POINT_NAMES)},3]      positions in N of POINT_NAMES, m",
        f"  jac[{len(POINT_NAMES)},3,12]   d pos / d y",
        f"  acc[{len(POINT_NAMES)},3]      convective acceleration d/dt(jac) z, m/s^2",
        f"  wmat[{len(ROT_NAMES)},3,12]  angular velocity omega = wmat z of ROT_NAMES, in N",
        f"  alc[{len(ROT_NAMES)},3]      convective angular acceleration d/dt(wmat) z",
        f"  rot[{len(FRAME_NAMES)},3,3]     rotation matrices (body -> N) of FRAME_NAMES",
        "  gy[13]          gradient of the front-contact constraint g (12), then z' g_yy z",
        '"""',
        "import math",
        "",
        "from numba import njit",
        "",
        f"PARAM_NAMES = {PARAM_NAMES!r}",
        f"POINT_NAMES = {POINT_NAMES!r}",
        f"ROT_NAMES = {ROT_NAMES!r}",
        f"FRAME_NAMES = {FRAME_NAMES!r}",
    ]
    return "\n".join(head + out) + "\n"


def generate(out_dir: Path) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    text = emit(derive())
    target = out_dir / "kinematics_gen.py"
    target.write_text(text)
    init = out_dir / "__init__.py"
    if not init.exists():
        init.write_text('"""Generated code (tools/gen_eom.py). Checked in; no sympy at run time."""\n')
    return target


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "observer/model/generated"))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    path = generate(Path(args.out))
    print(f"wrote {path} in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
