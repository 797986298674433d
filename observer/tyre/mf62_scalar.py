"""MF 6.2 steady state for one tyre and one point: numba ``@njit`` scalar path for the 800 Hz loop.

Same equations, same order and same guards as the vectorised ``mf62.py`` (thesis appendix A, MFeval
Solver.m; see that module for the equation notes); ``tests/tyre/test_tyre_scalar.py`` proves they agree.
ISO-W sign convention (``conventions.py``).

    pvec = params.to_vector()                      # once
    fx, fy, mx, my, mz, sigmax, sigmay, re = tyre_scalar(pvec, fz, kappa, alpha, gamma, vx, pressure)

``tyre_scalar`` applies the .tir limits and low-speed model (MFeval useMode 121);
``tyre_scalar_mode(pvec, ..., use_limits, use_alpha_star)`` selects the mode and returns everything:
(fx, fy, mx, my, mz, kxk, kya, sigmax, sigmay, mux, muy, t, mzr, re). ``pressure <= 0`` means
INFLPRES. The Mx form comes from pvec (the file's MX_FORM). Fz <= 0 gives zero forces and moments.
"""
from __future__ import annotations

import math

from numba import njit

# Index constants I_<NAME> into pvec (= params.IDX; numba freezes them as compile-time constants).
# Written out here, not generated at import, so that editing the layout edits this file and numba's
# on-disk cache (keyed on this file) is invalidated; tests/tyre/test_tyre_scalar.py checks them against IDX.
I_LONGVL = 0
I_VXLOW = 1
I_UNLOADED_RADIUS = 2
I_INFLPRES = 3
I_NOMPRES = 4
I_FNOMIN = 5
I_VERTICAL_STIFFNESS = 6
I_BREFF = 7
I_DREFF = 8
I_FREFF = 9
I_Q_RE0 = 10
I_Q_V1 = 11
I_PFZ1 = 12
I_LONGITUDINAL_STIFFNESS = 13
I_LATERAL_STIFFNESS = 14
I_PCFX1 = 15
I_PCFX2 = 16
I_PCFX3 = 17
I_PCFY1 = 18
I_PCFY2 = 19
I_PCFY3 = 20
I_PCX1 = 21
I_PDX1 = 22
I_PDX2 = 23
I_PDX3 = 24
I_PEX1 = 25
I_PEX2 = 26
I_PEX3 = 27
I_PEX4 = 28
I_PKX1 = 29
I_PKX2 = 30
I_PKX3 = 31
I_PHX1 = 32
I_PHX2 = 33
I_PVX1 = 34
I_PVX2 = 35
I_PPX1 = 36
I_PPX2 = 37
I_PPX3 = 38
I_PPX4 = 39
I_RBX1 = 40
I_RBX2 = 41
I_RBX3 = 42
I_RCX1 = 43
I_REX1 = 44
I_REX2 = 45
I_RHX1 = 46
I_QSX1 = 47
I_QSX2 = 48
I_QSX3 = 49
I_QSX4 = 50
I_QSX5 = 51
I_QSX6 = 52
I_QSX7 = 53
I_QSX8 = 54
I_QSX9 = 55
I_QSX10 = 56
I_QSX11 = 57
I_QSX12 = 58
I_QSX13 = 59
I_QSX14 = 60
I_PPMX1 = 61
I_PCY1 = 62
I_PDY1 = 63
I_PDY2 = 64
I_PDY3 = 65
I_PEY1 = 66
I_PEY2 = 67
I_PEY3 = 68
I_PEY4 = 69
I_PEY5 = 70
I_PKY1 = 71
I_PKY2 = 72
I_PKY3 = 73
I_PKY4 = 74
I_PKY5 = 75
I_PKY6 = 76
I_PKY7 = 77
I_PHY1 = 78
I_PHY2 = 79
I_PVY1 = 80
I_PVY2 = 81
I_PVY3 = 82
I_PVY4 = 83
I_PPY1 = 84
I_PPY2 = 85
I_PPY3 = 86
I_PPY4 = 87
I_PPY5 = 88
I_RBY1 = 89
I_RBY2 = 90
I_RBY3 = 91
I_RBY4 = 92
I_RCY1 = 93
I_REY1 = 94
I_REY2 = 95
I_RHY1 = 96
I_RHY2 = 97
I_RVY1 = 98
I_RVY2 = 99
I_RVY3 = 100
I_RVY4 = 101
I_RVY5 = 102
I_RVY6 = 103
I_QSY1 = 104
I_QSY2 = 105
I_QSY3 = 106
I_QSY4 = 107
I_QSY5 = 108
I_QSY6 = 109
I_QSY7 = 110
I_QSY8 = 111
I_QBZ1 = 112
I_QBZ2 = 113
I_QBZ3 = 114
I_QBZ4 = 115
I_QBZ5 = 116
I_QBZ9 = 117
I_QBZ10 = 118
I_QCZ1 = 119
I_QDZ1 = 120
I_QDZ2 = 121
I_QDZ3 = 122
I_QDZ4 = 123
I_QDZ6 = 124
I_QDZ7 = 125
I_QDZ8 = 126
I_QDZ9 = 127
I_QDZ10 = 128
I_QDZ11 = 129
I_QEZ1 = 130
I_QEZ2 = 131
I_QEZ3 = 132
I_QEZ4 = 133
I_QEZ5 = 134
I_QHZ1 = 135
I_QHZ2 = 136
I_QHZ3 = 137
I_QHZ4 = 138
I_PPZ1 = 139
I_PPZ2 = 140
I_SSZ1 = 141
I_SSZ2 = 142
I_SSZ3 = 143
I_SSZ4 = 144
I_LFZO = 145
I_LCX = 146
I_LMUX = 147
I_LEX = 148
I_LKX = 149
I_LHX = 150
I_LVX = 151
I_LCY = 152
I_LMUY = 153
I_LEY = 154
I_LKY = 155
I_LHY = 156
I_LVY = 157
I_LTR = 158
I_LRES = 159
I_LXAL = 160
I_LYKA = 161
I_LVYKA = 162
I_LS = 163
I_LKYC = 164
I_LKZC = 165
I_LVMX = 166
I_LMX = 167
I_LMY = 168
I_FZMIN = 169
I_FZMAX = 170
I_KPUMIN = 171
I_KPUMAX = 172
I_ALPMIN = 173
I_ALPMAX = 174
I_CAMMIN = 175
I_CAMMAX = 176
I_PRESMIN = 177
I_PRESMAX = 178
I_MX_FORM = 179

EPS = 1e-6


@njit(cache=True, inline="always")
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True, inline="always")
def _sign1(x):
    return 1.0 if x >= 0.0 else -1.0


@njit(cache=True)
def _fy0(p, fz, dfz, dpi, alpha_star, gs, vx, rs, low, use_limits, use_alpha_star):
    """Pure side slip Fy0 (4.E19-4.E30). Returns fy0, muy, kya, shy, svy, by, cy."""
    fz0p = p[I_LFZO] * p[I_FNOMIN]
    kya = (p[I_PKY1] * fz0p * (1 + p[I_PPY1] * dpi) * (1 - p[I_PKY3] * abs(gs))
           * math.sin(p[I_PKY4] * math.atan((fz / fz0p) / ((p[I_PKY2] + p[I_PKY5] * gs * gs)
                                                           * (1 + p[I_PPY2] * dpi)))) * p[I_LKY])
    svyg = fz * (p[I_PVY3] + p[I_PVY4] * dfz) * gs * p[I_LKYC] * p[I_LMUY]
    kyg0 = fz * (p[I_PKY6] + p[I_PKY7] * dfz) * (1 + p[I_PPY5] * dpi) * p[I_LKYC]
    shy = (p[I_PHY1] + p[I_PHY2] * dfz) * p[I_LHY] + (kyg0 * gs - svyg) / (kya + EPS * _sign1(kya))
    svy = fz * (p[I_PVY1] + p[I_PVY2] * dfz) * p[I_LVY] * p[I_LMUY] + svyg
    if low:
        shy *= rs
        svy *= rs
    alphay = alpha_star + shy
    cy = p[I_PCY1] * p[I_LCY]
    muy = ((p[I_PDY1] + p[I_PDY2] * dfz) * (1 + p[I_PPY3] * dpi + p[I_PPY4] * dpi * dpi)
           * (1 - p[I_PDY3] * gs * gs) * p[I_LMUY])
    dy = muy * fz
    ey = ((p[I_PEY1] + p[I_PEY2] * dfz)
          * (1 + p[I_PEY5] * gs * gs - (p[I_PEY3] + p[I_PEY4] * gs) * _sign1(alphay)) * p[I_LEY])
    if use_limits and ey > 1.0:
        ey = 1.0
    by = kya / (cy * dy + EPS * _sign1(dy))
    b = by * alphay
    fy0 = dy * math.sin(cy * math.atan(b - ey * (b - math.atan(b)))) + svy
    if use_alpha_star and vx < 0:
        fy0 = -fy0
    if fz == 0.0:
        muy = 0.0
    return fy0, muy, kya, shy, svy, by, cy


@njit(cache=True)
def tyre_scalar_mode(p, fz, kappa, alpha, gamma, vx, pressure, use_limits, use_alpha_star):
    """One point, chosen mode. Returns (fx, fy, mx, my, mz, kxk, kya, sigmax, sigmay, mux, muy, t, mzr, re)."""
    airborne = fz <= 0.0
    if fz < 0.0:
        fz = 0.0
    if not pressure > 0.0:
        pressure = p[I_INFLPRES]
    u_fz, u_kappa, u_vx = fz, kappa, vx
    r0 = p[I_UNLOADED_RADIUS]
    fz0 = p[I_FNOMIN]

    low = False
    rs = 1.0
    fz_mz = fz
    if use_limits:
        vxlow = p[I_VXLOW]
        low = abs(vx) <= vxlow
        if low:
            rs = 1.0 - 0.5 * (1.0 + math.cos(math.pi * vx / vxlow))
            kappa = kappa * abs(vx / vxlow)
        speed_sum = abs(vx) + abs(math.tan(alpha) * vx)
        if speed_sum < vxlow:
            alpha = alpha * speed_sum / vxlow
        alpha = min(max(alpha, p[I_ALPMIN]), p[I_ALPMAX])
        gamma = min(max(gamma, p[I_CAMMIN]), p[I_CAMMAX])
        fz = min(fz, p[I_FZMAX])
        fz_mz = max(fz, p[I_FZMIN])
        if fz <= 0.0:
            fz_mz = 0.0
        pressure = min(max(pressure, p[I_PRESMIN]), p[I_PRESMAX])
        kappa = min(max(kappa, p[I_KPUMIN]), p[I_KPUMAX])

    fz0p = p[I_LFZO] * fz0
    dfz = (fz - fz0p) / fz0p
    dpi = (pressure - p[I_NOMPRES]) / p[I_NOMPRES]
    if use_alpha_star:
        alpha_star = math.tan(alpha) * _sign(vx)
        gs = math.sin(gamma)
    else:
        alpha_star = alpha
        gs = gamma
    vsy = math.tan(alpha) * abs(vx)
    vc = math.sqrt(vx * vx + vsy * vsy)
    cos_ap = math.cos(math.acos(min(max(vx / (vc + EPS), -1.0), 1.0)))

    # pure longitudinal slip (A.1.1)
    cx = p[I_PCX1] * p[I_LCX]
    mux = ((p[I_PDX1] + p[I_PDX2] * dfz) * (1 + p[I_PPX3] * dpi + p[I_PPX4] * dpi * dpi)
           * (1 - p[I_PDX3] * gamma * gamma) * p[I_LMUX])
    if fz == 0.0:
        mux = 0.0
    dx = mux * fz
    kxk = (fz * (p[I_PKX1] + p[I_PKX2] * dfz) * math.exp(p[I_PKX3] * dfz)
           * (1 + p[I_PPX1] * dpi + p[I_PPX2] * dpi * dpi) * p[I_LKX])
    bx = kxk / (cx * dx + EPS * _sign1(dx))
    shx = (p[I_PHX1] + p[I_PHX2] * dfz) * p[I_LHX]
    svx = fz * (p[I_PVX1] + p[I_PVX2] * dfz) * p[I_LVX] * p[I_LMUX]
    if low:
        shx *= rs
        svx *= rs
    kappax = kappa + shx
    ex = (p[I_PEX1] + p[I_PEX2] * dfz + p[I_PEX3] * dfz * dfz) * (1 - p[I_PEX4] * _sign(kappax)) * p[I_LEX]
    if use_limits and ex > 1.0:
        ex = 1.0
    b = bx * kappax
    fx0 = dx * math.sin(cx * math.atan(b - ex * (b - math.atan(b)))) + svx
    if vx < 0:
        fx0 = -fx0

    # pure side slip (A.2.1)
    fy0, muy, kya, shy, svy, by, cy = _fy0(p, fz, dfz, dpi, alpha_star, gs, vx, rs, low,
                                          use_limits, use_alpha_star)

    # aligning-moment coefficients (A.5)
    sht = p[I_QHZ1] + p[I_QHZ2] * dfz + (p[I_QHZ3] + p[I_QHZ4] * dfz) * gs
    kya_prime = kya + EPS * _sign1(kya)
    alphar = alpha_star + shy + svy / kya_prime
    alphat = alpha_star + sht
    dt = ((p[I_QDZ1] + p[I_QDZ2] * dfz) * (1 - p[I_PPZ1] * dpi)
          * (1 + p[I_QDZ3] * gamma + p[I_QDZ4] * gamma * gamma) * fz_mz * (r0 / fz0p) * p[I_LTR])
    bt = ((p[I_QBZ1] + p[I_QBZ2] * dfz + p[I_QBZ3] * dfz * dfz)
          * (1 + p[I_QBZ4] * gamma + p[I_QBZ5] * abs(gamma)) * p[I_LKY] / p[I_LMUY])
    ct = p[I_QCZ1]
    et = ((p[I_QEZ1] + p[I_QEZ2] * dfz + p[I_QEZ3] * dfz * dfz)
          * (1 + (p[I_QEZ4] + p[I_QEZ5] * gs) * (2 / math.pi) * math.atan(bt * ct * alphat)))
    if use_limits and et > 1.0:
        et = 1.0
    dr = (fz_mz * r0 * ((p[I_QDZ6] + p[I_QDZ7] * dfz) * p[I_LRES]
                        + ((p[I_QDZ8] + p[I_QDZ9] * dfz) * (1 + p[I_PPZ2] * dpi)
                           + (p[I_QDZ10] + p[I_QDZ11] * dfz) * abs(gs)) * gs * p[I_LKZC])
          * p[I_LMUY] * _sign(vx) * math.cos(alpha_star))
    br = p[I_QBZ9] * p[I_LKY] / p[I_LMUY] + p[I_QBZ10] * by * cy

    # combined slip Fx (A.1.2)
    cxa = p[I_RCX1]
    exa = p[I_REX1] + p[I_REX2] * dfz
    if use_limits and exa > 1.0:
        exa = 1.0
    shxa = p[I_RHX1]
    bxa = (p[I_RBX1] + p[I_RBX3] * gs * gs) * math.cos(math.atan(p[I_RBX2] * kappa)) * p[I_LXAL]
    b0 = bxa * shxa
    gxa0 = math.cos(cxa * math.atan(b0 - exa * (b0 - math.atan(b0))))
    b1 = bxa * (alpha_star + shxa)
    gxa = math.cos(cxa * math.atan(b1 - exa * (b1 - math.atan(b1)))) / gxa0
    fx = gxa * fx0

    # combined slip Fy (A.2.2)
    dvyk = (muy * fz * (p[I_RVY1] + p[I_RVY2] * dfz + p[I_RVY3] * gs)
            * math.cos(math.atan(p[I_RVY4] * alpha_star)))
    svyk = dvyk * math.sin(p[I_RVY5] * math.atan(p[I_RVY6] * kappa)) * p[I_LVYKA]
    shyk = p[I_RHY1] + p[I_RHY2] * dfz
    eyk = p[I_REY1] + p[I_REY2] * dfz
    if use_limits and eyk > 1.0:
        eyk = 1.0
    cyk = p[I_RCY1]
    byk = (p[I_RBY1] + p[I_RBY4] * gs * gs) * math.cos(math.atan(p[I_RBY2] * (alpha_star - p[I_RBY3]))) * p[I_LYKA]  # noqa: E501
    b0 = byk * shyk
    gyk0 = math.cos(cyk * math.atan(b0 - eyk * (b0 - math.atan(b0))))
    b1 = byk * (kappa + shyk)
    gyk = math.cos(cyk * math.atan(b1 - eyk * (b1 - math.atan(b1)))) / gyk0
    if low:
        svyk *= rs
    fy = gyk * fy0 + svyk

    # overturning moment (A.3)
    fzmin = p[I_FZMIN]
    fz_mx = fz * (fz / fzmin) ** 2 if fz < fzmin else fz
    r0_lmx = r0 * p[I_LMX]
    mx = r0_lmx * (fy * (p[I_QSX13] + p[I_QSX14] * abs(gamma)) - fz_mx * p[I_QSX12] * gamma * abs(gamma))
    if p[I_MX_FORM] == 0.0:
        mx += r0_lmx * fz_mx * (
            p[I_QSX1] * p[I_LVMX] - p[I_QSX2] * gamma * (1 + p[I_PPMX1] * dpi) + p[I_QSX3] * fy / fz0
            + p[I_QSX4] * math.cos(p[I_QSX5] * math.atan((p[I_QSX6] * fz_mx / fz0) ** 2))
            * math.sin(p[I_QSX7] * gamma + p[I_QSX8] * math.atan(p[I_QSX9] * fy / fz0))
            + p[I_QSX10] * math.atan(p[I_QSX11] * fz_mx / fz0) * gamma)

    # rolling resistance moment (A48)
    fz_my = u_fz * (u_fz / fzmin) if u_fz < fzmin else u_fz
    v0 = p[I_LONGVL]
    my = 0.0
    if u_vx != 0.0:
        vr = u_vx / v0
        my = (-r0 * fz0 * p[I_LMY]
              * (p[I_QSY1] + p[I_QSY2] * fx / fz0 + p[I_QSY3] * abs(vr) + p[I_QSY4] * vr ** 4
                 + (p[I_QSY5] + p[I_QSY6] * fz_my / fz0) * gamma * gamma)
              * ((fz_my / fz0) ** p[I_QSY7] * (pressure / p[I_NOMPRES]) ** p[I_QSY8]))
        if u_vx < 0:
            my = -my
        high = p[I_VXLOW] / abs(u_vx) - 1.0
        lowlim = -1.0 - p[I_VXLOW] - high
        if lowlim <= u_kappa <= high:
            my *= math.sin((math.pi / 2) * (u_kappa + 1.0) / (high + 1.0))
        if u_kappa < lowlim:
            my = -my

    # aligning moment (A.5)
    ratio2 = (kxk / kya_prime) ** 2 * kappa * kappa
    alphar_eq = math.atan(math.sqrt(math.tan(alphar) ** 2 + ratio2)) * _sign(alphar)
    alphat_eq = math.atan(math.sqrt(math.tan(alphat) ** 2 + ratio2)) * _sign(alphat)
    s = r0 * (p[I_SSZ1] + p[I_SSZ2] * fy / fz0 + (p[I_SSZ3] + p[I_SSZ4] * dfz) * gamma) * p[I_LS]
    mzr = dr * math.cos(math.atan(br * alphar_eq))
    fy0_g0 = _fy0(p, fz, dfz, dpi, alpha_star, 0.0, vx, rs, low, use_limits, use_alpha_star)[0]
    ba = bt * alphat_eq
    t = dt * math.cos(ct * math.atan(ba - et * (ba - math.atan(ba)))) * cos_ap * p[I_LFZO]
    if low:
        t *= rs
        mzr *= rs
    mz = -t * gyk * fy0_g0 + mzr + s * fx

    # relaxation lengths (A.6, eqs. 5.12, 5.16)
    cx_s = p[I_LONGITUDINAL_STIFFNESS] * (1 + p[I_PCFX1] * dfz + p[I_PCFX2] * dfz * dfz) * (1 + p[I_PCFX3] * dpi)  # noqa: E501
    cy_s = p[I_LATERAL_STIFFNESS] * (1 + p[I_PCFY1] * dfz + p[I_PCFY2] * dfz * dfz) * (1 + p[I_PCFY3] * dpi)  # noqa: E501
    sigmax = abs(kxk / cx_s)
    sigmay = abs(kya / cy_s)

    # effective rolling radius (MFeval calculateRe)
    cz = p[I_VERTICAL_STIFFNESS] * (1 + p[I_PFZ1] * dpi)
    defl = (fz0 / cz) * (p[I_DREFF] * math.atan(p[I_BREFF] * u_fz / fz0) + p[I_FREFF] * u_fz / fz0)
    re = r0 * 0.965
    for _ in range(50):
        omega = (u_kappa * u_vx + u_vx) / re
        re_new = r0 * (p[I_Q_RE0] + p[I_Q_V1] * (omega * r0 / v0) ** 2) - defl
        if abs(re_new - re) <= 1e-9:
            re = re_new
            break
        re = re_new

    if use_limits:
        muy = abs(muy)
    if airborne:
        fx = fy = mx = my = mz = 0.0
    return fx, fy, mx, my, mz, kxk, kya, sigmax, sigmay, mux, muy, t, mzr, re


@njit(cache=True)
def tyre_scalar(p, fz, kappa, alpha, gamma, vx, pressure):
    """One point with the .tir limits (useMode 121): (fx, fy, mx, my, mz, sigmax, sigmay, re), ISO-W."""
    r = tyre_scalar_mode(p, fz, kappa, alpha, gamma, vx, pressure, True, True)
    return r[0], r[1], r[2], r[3], r[4], r[7], r[8], r[13]
