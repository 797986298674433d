"""MF-Tyre / MF-Swift 6.2 steady state, vectorised over numpy arrays (thesis appendix A; MFeval 4.0).

Sign convention: ISO-W (see ``conventions.py``). Inputs: vertical load ``fz`` (N, > 0 loaded), slip
ratio ``kappa`` (-1 locked wheel), slip angle ``alpha`` (rad), inclination (camber) ``gamma`` (rad),
contact-centre forward speed ``vx`` (m/s), inflation pressure ``pressure`` (Pa; None or <= 0 means
the file's INFLPRES). All broadcast together.

The equations follow MFeval's Solver.m, the implementation checked against TNO's solver, including
its documented departures from the book: Dt and Bt as in Besselink's paper (A58, A60), alpha_eq
with arctan/tan (A54, A55), s with Fz0 (A56), t scaled by LFZO, My as in (A48), Mx as in
Besselink's draft eq. (49), and the "empirical" low-load reductions of Mx and My. Equation numbers
in comments are Pacejka's (4.Exx) as in MFeval, with the thesis's (A.x).

``mode`` is MFeval's useMode, three digits:
  hundreds 1 = apply the .tir limits and the low-speed model (default), 2 = no limits;
  tens     1 = alpha* = alpha, gamma* = gamma; 2 = alpha* = tan(alpha) sign(Vx), gamma* = sin(gamma);
  units    1 = combined slip without turn slip (turn slip, 2, is not implemented: the thesis omits it, 5.2.14).
Mode 221 reproduces MFeval useMode 221, the mode of the public reference vectors.

Mx has two forms (A.3), chosen by ``mx_form`` or the file's MX_FORM:
  'GENERAL'    MFeval's eq. (49): QSX1..QSX11 terms plus the QSX12..QSX14 terms;
  'MOTORCYCLE' the thesis's eq. (A.4): Mx = R0 LMX (Fy (QSX13 + QSX14 |gamma|) - Fz QSX12 gamma |gamma|).
With QSX1..QSX11 = 0 the two agree.

Guards: Fz <= 0 (wheel in the air) gives zero forces and moments; Vx = 0 and Fz = 0 divide by
nothing (the epsilons of MFeval, eq. 4.E6a, plus explicit guards where MFeval relies on later masking).
"""
from __future__ import annotations

import numpy as np

from observer.tyre.params import TyreParams

EPS = 1e-6   # MFeval's epsilon (Pacejka eq. 4.E6a): epsilon_x, _y, _k, _v

OUTPUTS = ("fx", "fy", "fz", "mx", "my", "mz", "kxk", "kya", "sigmax", "sigmay", "mux", "muy",
           "t", "mzr", "re", "omega", "cx", "cy")


def parse_mode(mode: int) -> tuple[bool, bool]:
    """(use_limits, use_alpha_star) from an MFeval useMode number; ValueError if not supported."""
    mode = int(mode)
    hundreds, tens, units = mode // 100, (mode // 10) % 10, mode % 10
    if not 100 <= mode <= 999 or hundreds not in (1, 2) or tens not in (1, 2) or units not in (1, 2):
        raise ValueError(f"mode {mode}: expected an MFeval useMode like 121 or 221")
    if units == 2:
        raise ValueError(f"mode {mode}: turn slip (units digit 2) is not implemented (thesis 5.2.14)")
    return hundreds == 1, tens == 2


def _sign1(x):
    """sign(x) with sign(0) = 1 (MFeval's guard before dividing)."""
    return np.where(x >= 0.0, 1.0, -1.0)


def _fy0(P, fz, dfz, dpi, alpha_star, gamma_star, vx, rs, low, use_limits, use_alpha_star):
    """Pure side slip Fy0 (4.E19-4.E30, A.3). Returns Fy0, muy, Kya, SHy, SVy, By, Cy."""
    fz0p = P["LFZO"] * P["FNOMIN"]
    gs = gamma_star
    kya = (P["PKY1"] * fz0p * (1 + P["PPY1"] * dpi) * (1 - P["PKY3"] * np.abs(gs))
           * np.sin(P["PKY4"] * np.arctan((fz / fz0p) / ((P["PKY2"] + P["PKY5"] * gs ** 2)
                                                          * (1 + P["PPY2"] * dpi)))) * P["LKY"])   # 4.E25
    svyg = fz * (P["PVY3"] + P["PVY4"] * dfz) * gs * P["LKYC"] * P["LMUY"]                     # 4.E28
    kyg0 = fz * (P["PKY6"] + P["PKY7"] * dfz) * (1 + P["PPY5"] * dpi) * P["LKYC"]             # 4.E30
    shy = (P["PHY1"] + P["PHY2"] * dfz) * P["LHY"] + (kyg0 * gs - svyg) / (kya + EPS * _sign1(kya))  # 4.E27
    svy = fz * (P["PVY1"] + P["PVY2"] * dfz) * P["LVY"] * P["LMUY"] + svyg                     # 4.E29
    shy = np.where(low, shy * rs, shy)
    svy = np.where(low, svy * rs, svy)
    alphay = alpha_star + shy                                                                   # 4.E20
    cy = P["PCY1"] * P["LCY"]                                                                   # 4.E21
    muy = ((P["PDY1"] + P["PDY2"] * dfz) * (1 + P["PPY3"] * dpi + P["PPY4"] * dpi ** 2)
           * (1 - P["PDY3"] * gs ** 2) * P["LMUY"])                                            # 4.E23
    dy = muy * fz                                                                               # 4.E22
    ey = ((P["PEY1"] + P["PEY2"] * dfz)
          * (1 + P["PEY5"] * gs ** 2 - (P["PEY3"] + P["PEY4"] * gs) * _sign1(alphay)) * P["LEY"])  # 4.E24
    if use_limits:
        ey = np.minimum(ey, 1.0)
    by = kya / (cy * dy + EPS * _sign1(dy))                                                     # 4.E26
    bx = by * alphay
    fy0 = dy * np.sin(cy * np.arctan(bx - ey * (bx - np.arctan(bx)))) + svy                    # 4.E19
    if use_alpha_star:
        fy0 = np.where(vx < 0, -fy0, fy0)
    muy = np.where(fz == 0, 0.0, muy)
    return fy0, muy, kya, shy, svy, by, cy


def _gyk(P, dfz, kappa, alpha_star, gamma_star):
    """Combined-slip weighting of Fy, G_yk (4.E59-4.E65, A.2.2)."""
    shyk = P["RHY1"] + P["RHY2"] * dfz
    eyk = P["REY1"] + P["REY2"] * dfz
    cyk = P["RCY1"]
    byk = ((P["RBY1"] + P["RBY4"] * gamma_star ** 2)
           * np.cos(np.arctan(P["RBY2"] * (alpha_star - P["RBY3"]))) * P["LYKA"])
    return shyk, eyk, cyk, byk


def mf62_steady(params: TyreParams, fz, kappa, alpha, gamma, vx, pressure=None, mode: int = 121,
                mx_form: str | None = None) -> dict[str, np.ndarray]:
    """Steady-state forces, moments and derived quantities (ISO-W) for every input point.

    Returns a dict of float64 arrays: fx, fy (N), fz (N, the load used), mx, my, mz (N m), kxk (N),
    kya (N/rad), sigmax, sigmay (m), mux, muy, t (m, pneumatic trail), mzr (N m, residual moment),
    re (m, effective rolling radius), omega (rad/s, free-rolling-consistent spin), cx, cy (N/m).
    """
    use_limits, use_alpha_star = parse_mode(mode)
    P = params.values
    form = (mx_form or params.mx_form).upper()
    if form not in ("GENERAL", "MOTORCYCLE"):
        raise ValueError(f"mx_form {mx_form!r}: expected 'GENERAL' or 'MOTORCYCLE'")
    if pressure is None:
        pressure = 0.0
    fz, kappa, alpha, gamma, vx, p = (np.array(a, dtype=np.float64) for a in
                                      np.broadcast_arrays(fz, kappa, alpha, gamma, vx, pressure))
    for name, a in (("fz", fz), ("kappa", kappa), ("alpha", alpha), ("gamma", gamma), ("vx", vx),
                    ("pressure", p)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"input {name} has a non-finite value")
    with np.errstate(divide="ignore", invalid="ignore"):
        return _steady(P, fz, kappa, alpha, gamma, vx, p, use_limits, use_alpha_star, form)


def _steady(P, fz, kappa, alpha, gamma, vx, p, use_limits, use_alpha_star, form):
    airborne = fz <= 0
    fz = np.maximum(fz, 0.0)
    p = np.where(p > 0, p, P["INFLPRES"])
    u_fz, u_kappa, u_vx = fz.copy(), kappa.copy(), vx.copy()
    r0, fz0 = P["UNLOADED_RADIUS"], P["FNOMIN"]

    # --- limits and low-speed model (MFeval parseInputs) --------------------
    if use_limits:
        vxlow = P["VXLOW"]
        low = np.abs(vx) <= vxlow
        rs = np.where(low, 1 - 0.5 * (1 + np.cos(np.pi * vx / vxlow)), 1.0)   # smooth reduction
        rl = np.where(low, np.abs(vx / vxlow), 1.0)                            # linear reduction
        kappa = kappa * rl
        vsy = np.tan(alpha) * vx
        speed_sum = np.abs(vx) + np.abs(vsy)
        alpha = np.where(speed_sum < vxlow, alpha * speed_sum / vxlow, alpha)
        alpha = np.clip(alpha, P["ALPMIN"], P["ALPMAX"])
        gamma = np.clip(gamma, P["CAMMIN"], P["CAMMAX"])
        fz = np.minimum(fz, P["FZMAX"])
        fz_mz = np.where(fz < P["FZMIN"], P["FZMIN"], fz)
        fz_mz = np.where(fz <= 0, 0.0, fz_mz)
        p = np.clip(p, P["PRESMIN"], P["PRESMAX"])
        kappa = np.clip(kappa, P["KPUMIN"], P["KPUMAX"])
    else:
        low = np.zeros(fz.shape, dtype=bool)
        rs = np.ones(fz.shape)
        fz_mz = fz

    # --- basic quantities (calculateBasic) ----------------------------------
    fz0p = P["LFZO"] * fz0                                                     # 4.E1
    dfz = (fz - fz0p) / fz0p                                                   # 4.E2a
    dpi = (p - P["NOMPRES"]) / P["NOMPRES"]                                    # 4.E2b
    if use_alpha_star:
        alpha_star = np.tan(alpha) * np.sign(vx)                               # 4.E3, eq. 5.4
        gamma_star = np.sin(gamma)                                             # 4.E4
    else:
        alpha_star, gamma_star = alpha, gamma
    vsy = np.tan(alpha) * np.abs(vx)
    vc = np.sqrt(vx ** 2 + vsy ** 2)
    alpha_prime = np.arccos(vx / (vc + EPS))                                   # 4.E6 (Vc >= 0)
    cos_ap = np.cos(alpha_prime)

    # --- pure longitudinal slip Fx0 (A.1.1) -----------------------------------
    cx = P["PCX1"] * P["LCX"]                                                  # 4.E11
    mux = ((P["PDX1"] + P["PDX2"] * dfz) * (1 + P["PPX3"] * dpi + P["PPX4"] * dpi ** 2)
           * (1 - P["PDX3"] * gamma ** 2) * P["LMUX"])                         # 4.E13
    mux = np.where(fz == 0, 0.0, mux)
    dx = mux * fz                                                              # 4.E12
    kxk = (fz * (P["PKX1"] + P["PKX2"] * dfz) * np.exp(P["PKX3"] * dfz)
           * (1 + P["PPX1"] * dpi + P["PPX2"] * dpi ** 2) * P["LKX"])          # 4.E15
    bx = kxk / (cx * dx + EPS * _sign1(dx))                                    # 4.E16
    shx = (P["PHX1"] + P["PHX2"] * dfz) * P["LHX"]                             # 4.E17
    svx = fz * (P["PVX1"] + P["PVX2"] * dfz) * P["LVX"] * P["LMUX"]            # 4.E18
    shx = np.where(low, shx * rs, shx)
    svx = np.where(low, svx * rs, svx)
    kappax = kappa + shx                                                       # 4.E10
    ex = ((P["PEX1"] + P["PEX2"] * dfz + P["PEX3"] * dfz ** 2)
          * (1 - P["PEX4"] * np.sign(kappax)) * P["LEX"])                      # 4.E14
    if use_limits:
        ex = np.minimum(ex, 1.0)
    bk = bx * kappax
    fx0 = dx * np.sin(cx * np.arctan(bk - ex * (bk - np.arctan(bk)))) + svx    # 4.E9
    fx0 = np.where(vx < 0, -fx0, fx0)

    # --- pure side slip Fy0 (A.2.1) -------------------------------------------
    fy0, muy, kya, shy, svy, by, cy = _fy0(P, fz, dfz, dpi, alpha_star, gamma_star, vx, rs, low,
                                          use_limits, use_alpha_star)

    # --- aligning-moment coefficients (calculateMz0, A.5) ---------------------
    sht = P["QHZ1"] + P["QHZ2"] * dfz + (P["QHZ3"] + P["QHZ4"] * dfz) * gamma_star   # 4.E35
    kya_prime = kya + EPS * _sign1(kya)                                        # 4.E39
    alphar = alpha_star + shy + svy / kya_prime                                # 4.E37, 4.E38
    alphat = alpha_star + sht                                                  # 4.E34
    dt = ((P["QDZ1"] + P["QDZ2"] * dfz) * (1 - P["PPZ1"] * dpi)
          * (1 + P["QDZ3"] * gamma + P["QDZ4"] * gamma ** 2) * fz_mz * (r0 / fz0p) * P["LTR"])  # A60
    bt = ((P["QBZ1"] + P["QBZ2"] * dfz + P["QBZ3"] * dfz ** 2)
          * (1 + P["QBZ4"] * gamma + P["QBZ5"] * np.abs(gamma)) * P["LKY"] / P["LMUY"])         # A58
    ct = P["QCZ1"]                                                             # 4.E41
    et = ((P["QEZ1"] + P["QEZ2"] * dfz + P["QEZ3"] * dfz ** 2)
          * (1 + (P["QEZ4"] + P["QEZ5"] * gamma_star) * (2 / np.pi) * np.arctan(bt * ct * alphat)))  # 4.E44
    if use_limits:
        et = np.minimum(et, 1.0)
    dr = (fz_mz * r0 * ((P["QDZ6"] + P["QDZ7"] * dfz) * P["LRES"]
                        + ((P["QDZ8"] + P["QDZ9"] * dfz) * (1 + P["PPZ2"] * dpi)
                           + (P["QDZ10"] + P["QDZ11"] * dfz) * np.abs(gamma_star)) * gamma_star * P["LKZC"])
          * P["LMUY"] * np.sign(vx) * np.cos(alpha_star))                      # 4.E47
    br = P["QBZ9"] * P["LKY"] / P["LMUY"] + P["QBZ10"] * by * cy               # 4.E45

    # --- combined slip Fx (A.1.2) ---------------------------------------------
    cxa = P["RCX1"]                                                            # 4.E55
    exa = P["REX1"] + P["REX2"] * dfz                                          # 4.E56
    if use_limits:
        exa = np.minimum(exa, 1.0)
    shxa = P["RHX1"]                                                           # 4.E57
    bxa = (P["RBX1"] + P["RBX3"] * gamma_star ** 2) * np.cos(np.arctan(P["RBX2"] * kappa)) * P["LXAL"]  # 4.E54
    alphas = alpha_star + shxa                                                 # 4.E53
    b0 = bxa * shxa
    gxa0 = np.cos(cxa * np.arctan(b0 - exa * (b0 - np.arctan(b0))))            # 4.E52
    b1 = bxa * alphas
    gxa = np.cos(cxa * np.arctan(b1 - exa * (b1 - np.arctan(b1)))) / gxa0      # 4.E51
    fx = gxa * fx0                                                             # 4.E50, A.1

    # --- combined slip Fy (A.2.2) ---------------------------------------------
    dvyk = (muy * fz * (P["RVY1"] + P["RVY2"] * dfz + P["RVY3"] * gamma_star)
            * np.cos(np.arctan(P["RVY4"] * alpha_star)))                       # 4.E67
    svyk = dvyk * np.sin(P["RVY5"] * np.arctan(P["RVY6"] * kappa)) * P["LVYKA"]  # 4.E66
    shyk, eyk, cyk, byk = _gyk(P, dfz, kappa, alpha_star, gamma_star)
    if use_limits:
        eyk = np.minimum(eyk, 1.0)
    kappas = kappa + shyk                                                      # 4.E61
    b0 = byk * shyk
    gyk0 = np.cos(cyk * np.arctan(b0 - eyk * (b0 - np.arctan(b0))))            # 4.E60
    b1 = byk * kappas
    gyk = np.cos(cyk * np.arctan(b1 - eyk * (b1 - np.arctan(b1)))) / gyk0      # 4.E59
    svyk = np.where(low, svyk * rs, svyk)
    fy = gyk * fy0 + svyk                                                      # 4.E58, A.2

    # --- overturning moment Mx (A.3) ------------------------------------------
    fzmin = P["FZMIN"]
    fz_mx = np.where(fz < fzmin, fz * (fz / np.where(fzmin > 0, fzmin, 1.0)) ** 2, fz)  # low-load reduction
    r0_lmx = r0 * P["LMX"]
    motorcycle = r0_lmx * (fy * (P["QSX13"] + P["QSX14"] * np.abs(gamma))
                           - fz_mx * P["QSX12"] * gamma * np.abs(gamma))      # A.4
    if form == "MOTORCYCLE":
        mx = motorcycle
    else:
        mx = (r0_lmx * fz_mx * (
            P["QSX1"] * P["LVMX"] - P["QSX2"] * gamma * (1 + P["PPMX1"] * dpi) + P["QSX3"] * fy / fz0
            + P["QSX4"] * np.cos(P["QSX5"] * np.arctan((P["QSX6"] * fz_mx / fz0) ** 2))
            * np.sin(P["QSX7"] * gamma + P["QSX8"] * np.arctan(P["QSX9"] * fy / fz0))
            + P["QSX10"] * np.arctan(P["QSX11"] * fz_mx / fz0) * gamma) + motorcycle)   # Besselink (49)

    # --- rolling resistance moment My (A.4 of the thesis = A48) -----------------
    fz_my = np.where(u_fz < fzmin, u_fz * (u_fz / np.where(fzmin > 0, fzmin, 1.0)), u_fz)
    v0 = P["LONGVL"]
    my = (-r0 * fz0 * P["LMY"]
          * (P["QSY1"] + P["QSY2"] * fx / fz0 + P["QSY3"] * np.abs(u_vx / v0) + P["QSY4"] * (u_vx / v0) ** 4
             + (P["QSY5"] + P["QSY6"] * fz_my / fz0) * gamma ** 2)
          * ((fz_my / fz0) ** P["QSY7"] * (p / P["NOMPRES"]) ** P["QSY8"]))   # A48
    my = np.where(u_vx < 0, -my, my)
    abs_vx = np.where(u_vx == 0, 1.0, np.abs(u_vx))
    high = P["VXLOW"] / abs_vx - 1
    lowlim = -1 - P["VXLOW"] - high
    in_band = (u_kappa >= lowlim) & (u_kappa <= high)
    my = np.where(in_band, my * np.sin((np.pi / 2) * (u_kappa + 1) / (high + 1)), my)  # MFeval low-speed
    my = np.where(u_kappa < lowlim, -my, my)
    my = np.where(u_vx == 0, 0.0, my)

    # --- aligning moment Mz (A.5) -----------------------------------------------
    ratio2 = (kxk / kya_prime) ** 2 * kappa ** 2
    alphar_eq = np.arctan(np.sqrt(np.tan(alphar) ** 2 + ratio2)) * np.sign(alphar)   # A54
    alphat_eq = np.arctan(np.sqrt(np.tan(alphat) ** 2 + ratio2)) * np.sign(alphat)   # A55
    s = r0 * (P["SSZ1"] + P["SSZ2"] * fy / fz0 + (P["SSZ3"] + P["SSZ4"] * dfz) * gamma) * P["LS"]  # A56
    mzr = dr * np.cos(np.arctan(br * alphar_eq))                               # 4.E75 (Cr = 1)
    fy0_g0 = _fy0(P, fz, dfz, dpi, alpha_star, np.zeros_like(fz), vx, rs, low, use_limits, use_alpha_star)[0]
    fy_prime = gyk * fy0_g0                                                    # 4.E74: Gyk Fy0 at gamma = 0
    ba = bt * alphat_eq
    t = dt * np.cos(ct * np.arctan(ba - et * (ba - np.arctan(ba)))) * cos_ap * P["LFZO"]   # 4.E73, A.7
    t = np.where(low, t * rs, t)
    mzr = np.where(low, mzr * rs, mzr)
    mz = -t * fy_prime + mzr + s * fx                                          # 4.E71, A.6

    # --- relaxation lengths (A.6; eqs. 5.12, 5.16) -------------------------------
    cx_s = (P["LONGITUDINAL_STIFFNESS"] * (1 + P["PCFX1"] * dfz + P["PCFX2"] * dfz ** 2)
            * (1 + P["PCFX3"] * dpi))
    cy_s = (P["LATERAL_STIFFNESS"] * (1 + P["PCFY1"] * dfz + P["PCFY2"] * dfz ** 2)
            * (1 + P["PCFY3"] * dpi))
    sigmax = np.abs(kxk / cx_s)
    sigmay = np.abs(kya / cy_s)

    # --- effective rolling radius (MFeval calculateRe) ---------------------------
    re, omega = effective_rolling_radius(P, u_fz, u_kappa, u_vx, dpi)

    zero = np.zeros_like(fz)
    out = {
        "fx": np.where(airborne, zero, fx), "fy": np.where(airborne, zero, fy), "fz": u_fz,
        "mx": np.where(airborne, zero, mx), "my": np.where(airborne, zero, my),
        "mz": np.where(airborne, zero, mz), "kxk": kxk, "kya": kya, "sigmax": sigmax, "sigmay": sigmay,
        "mux": mux, "muy": np.abs(muy) if use_limits else muy, "t": t, "mzr": mzr, "re": re,
        "omega": omega, "cx": cx_s, "cy": cy_s,
    }
    return out


def effective_rolling_radius(P, fz, kappa, vx, dpi, iterations: int = 50):
    """Re and the spin omega = (1 + kappa) Vx / Re, by MFeval's fixed-point iteration.

    Re = R0 (Q_RE0 + Q_V1 (omega R0 / V0)^2) - (Fz0 / Cz) (DREFF atan(BREFF Fz/Fz0) + FREFF Fz/Fz0).
    """
    r0, fz0, v0 = P["UNLOADED_RADIUS"], P["FNOMIN"], P["LONGVL"]
    cz = P["VERTICAL_STIFFNESS"] * (1 + P["PFZ1"] * dpi)
    deflection = (fz0 / cz) * (P["DREFF"] * np.arctan(P["BREFF"] * fz / fz0) + P["FREFF"] * fz / fz0)
    re = np.full(fz.shape, r0 * 0.965)
    omega = np.zeros(fz.shape)
    for _ in range(iterations):
        omega = (kappa * vx + vx) / re
        re_new = r0 * (P["Q_RE0"] + P["Q_V1"] * (omega * r0 / v0) ** 2) - deflection
        done = np.all(np.abs(re_new - re) <= 1e-9)
        re = re_new
        if done:
            break
    omega = (kappa * vx + vx) / re
    return re, omega
