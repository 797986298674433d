"""Relaxation lengths (5.12, 5.16) and the first-order transient stepped exactly."""
from __future__ import annotations

import math

import numpy as np
import pytest

from observer.tyre.mf62 import mf62_steady
from observer.tyre.mf62_scalar import tyre_scalar
from observer.tyre.relaxation import SlipRelaxation, relax_step, transient_tyre_step

from .conftest import thesis_tyre


def test_relaxation_lengths_are_stiffness_ratios():
    p = thesis_tyre("dunlop_d211_front_initial").replace(PCFX1=0.2, PCFX2=-0.1, PCFY1=0.3, PCFY3=0.5)
    fz, pr = 1800.0, 2.7e5
    out = mf62_steady(p, fz, 0.0, 0.0, 0.3, 20.0, pr)
    dfz = (fz - p["FNOMIN"]) / p["FNOMIN"]
    dpi = (pr - p["NOMPRES"]) / p["NOMPRES"]
    cx = p["LONGITUDINAL_STIFFNESS"] * (1 + 0.2 * dfz - 0.1 * dfz ** 2)
    cy = p["LATERAL_STIFFNESS"] * (1 + 0.3 * dfz) * (1 + 0.5 * dpi)
    assert out["sigmax"] == pytest.approx(out["kxk"] / cx, rel=1e-12)
    assert out["sigmay"] == pytest.approx(abs(out["kya"]) / cy, rel=1e-12)
    assert 0.05 < out["sigmax"] < 0.5 and 0.05 < out["sigmay"] < 0.5


def test_exact_step_matches_the_ode_solution():
    sigma, vx, dt = 0.15, 30.0, 1 / 800
    x, target = 0.0, 0.05
    for k in range(1, 41):
        x = relax_step(x, target, vx, sigma, dt)
        assert x == pytest.approx(target * (1 - math.exp(-vx * k * dt / sigma)), rel=1e-12)
    # after rolling one relaxation length the response has reached 63 % (5.2.4)
    y = relax_step(0.0, 1.0, vx, sigma, sigma / vx)
    assert y == pytest.approx(1 - math.exp(-1), rel=1e-12)


def test_stable_at_any_step_and_degenerate_cases():
    assert relax_step(0.3, 0.1, 50.0, 0.1, 10.0) == pytest.approx(0.1)        # huge step: no overshoot
    assert relax_step(0.3, 0.1, 0.0, 0.1, 0.01) == 0.3                        # standstill: frozen
    assert relax_step(0.3, 0.1, 20.0, 0.0, 0.01) == 0.1                       # sigma 0 (Fz 0): instantaneous
    assert relax_step(0.3, 0.1, -20.0, 0.1, 0.01) == relax_step(0.3, 0.1, 20.0, 0.1, 0.01)   # |Vx|


def test_transient_tyre_converges_to_steady_state():
    p = thesis_tyre("dunlop_d211_rear_tuned")
    pvec = p.to_vector()
    state = np.zeros(2)
    fz, kappa, alpha, gamma, vx, dt = 1600.0, 0.06, 0.03, 0.7, 25.0, 1 / 800
    fys = []
    for _ in range(800):
        fx, fy, *_rest = transient_tyre_step(pvec, state, fz, kappa, alpha, gamma, vx, 0.0, dt)
        fys.append(fy)
    steady = tyre_scalar(pvec, fz, kappa, alpha, gamma, vx, 0.0)
    assert fx == pytest.approx(steady[0], rel=1e-6) and fy == pytest.approx(steady[1], rel=1e-6)
    # the first step sees zero slip: pure camber thrust
    camber_only = tyre_scalar(pvec, fz, 0.0, 0.0, gamma, vx, 0.0)[1]
    assert fys[0] == pytest.approx(camber_only)
    # a slip-angle step alone: monotonic approach, 63 % of the way after rolling sigma_y
    state = np.zeros(2)
    fy_ss, sigmay = (lambda r: (r[1], r[6]))(tyre_scalar(pvec, fz, 0.0, 0.003, 0.0, vx, 0.0))  # linear range
    n63 = round(sigmay / vx / dt)
    lateral = [transient_tyre_step(pvec, state, fz, 0.0, 0.003, 0.0, vx, 0.0, dt)[1] for _ in range(400)]
    assert np.all(np.diff(lateral) <= 1e-9)
    assert lateral[n63] / fy_ss == pytest.approx(1 - math.exp(-n63 * vx * dt / sigmay), abs=0.02)


def test_vectorised_relaxation_matches_scalar():
    rel = SlipRelaxation(3)
    vx = np.array([10.0, 0.0, 40.0])
    sig = np.array([0.1, 0.2, 0.0])
    k, a = rel.step(np.array([0.1, 0.1, 0.1]), np.array([0.02, 0.02, 0.02]), vx, sig, sig, 0.01)
    for i in range(3):
        assert k[i] == pytest.approx(relax_step(0.0, 0.1, vx[i], sig[i], 0.01))
        assert a[i] == pytest.approx(relax_step(0.0, 0.02, vx[i], sig[i], 0.01))
