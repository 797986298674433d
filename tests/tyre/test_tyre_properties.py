"""Property tests over the full motorcycle input ranges (hypothesis), and symmetries.

The thesis tyres are symmetric in pure slip (5.4: all shifts zero, PEY3 = 0; QBZ4 = QDZ3 = 0 in the
.tir files): Fy, Mz and Mx are odd and Fx, My even under (alpha, gamma) -> (-alpha, -gamma). In
combined slip the tables' rBy3 = -0.05914 (Sharp's alpha shift of the Fy reduction G_yk) breaks
that; with RBY3 = 0 the symmetry holds for every kappa.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from observer.tyre.mf62 import mf62_steady
from observer.tyre.mf62_scalar import tyre_scalar_mode

from .conftest import THESIS_TYRES, thesis_tyre

TYRES = {name: thesis_tyre(name) for name in THESIS_TYRES}
VECTORS = {name: p.to_vector() for name, p in TYRES.items()}
# symmetric twins: RBY3 = 0, and motorcycle Mx terms switched on so the Mx symmetry is not vacuous
SYMMETRIC = {name: p.replace(RBY3=0.0, QSX12=0.4, QSX13=-0.05, QSX14=0.2) for name, p in TYRES.items()}

fz_s = st.floats(-2000.0, 12000.0)
kappa_s = st.floats(-1.5, 1.5)
alpha_s = st.floats(-1.5, 1.5)                         # beyond the .tir limits on purpose
gamma_s = st.floats(-math.radians(60), math.radians(60))
vx_s = st.one_of(st.floats(-80.0, 80.0), st.sampled_from([0.0, 1e-9, -1e-9, 1.0, -1.0]))
p_s = st.one_of(st.just(0.0), st.floats(1e5, 4e5))
name_s = st.sampled_from(THESIS_TYRES)
mode_s = st.sampled_from([121, 221])


@settings(max_examples=300, deadline=None)
@given(name_s, mode_s, fz_s, kappa_s, alpha_s, gamma_s, vx_s, p_s)
def test_outputs_finite_everywhere(name, mode, fz, kappa, alpha, gamma, vx, p):
    out = tyre_scalar_mode(VECTORS[name], fz, kappa, alpha, gamma, vx, p, mode == 121, True)
    assert all(math.isfinite(v) for v in out), out
    fx, fy = out[0], out[1]
    if fz <= 0:
        assert out[:5] == (0.0, 0.0, 0.0, 0.0, 0.0)
    else:
        # friction bound: |F| <= Dx + Dy + |SVy| (Gxa, Gyk <= 1; the camber shift SVyg < Fz here)
        assert math.hypot(fx, fy) <= (abs(out[9]) + abs(out[10]) + 1.0) * fz + 1e-6


@settings(max_examples=150, deadline=None)
@given(name_s, fz_s, kappa_s, alpha_s, gamma_s, vx_s)
def test_vectorised_finite_everywhere(name, fz, kappa, alpha, gamma, vx):
    out = mf62_steady(TYRES[name], np.array([fz, fz]), kappa, alpha, gamma, vx, mode=221)
    for key, value in out.items():
        assert np.all(np.isfinite(value)), key


@settings(max_examples=200, deadline=None)
@given(name_s, st.floats(100.0, 5000.0), st.floats(-0.9, 0.9), st.floats(-0.45, 0.45), gamma_s,
       st.floats(2.0, 70.0))
def test_mirror_symmetry(name, fz, kappa, alpha, gamma, vx):
    for params, k in ((SYMMETRIC[name], kappa), (TYRES[name], 0.0)):   # combined (RBY3 = 0); pure, as printed
        a = mf62_steady(params, fz, k, alpha, gamma, vx)
        b = mf62_steady(params, fz, k, -alpha, -gamma, vx)
        for key, sign in (("fx", 1), ("fy", -1), ("mx", -1), ("my", 1), ("mz", -1), ("t", 1), ("kya", 1)):
            assert abs(a[key] - sign * b[key]) <= 1e-9 * fz * (1 + abs(a[key])), (key, k)


def test_printed_rby3_makes_combined_slip_asymmetric():
    p = TYRES["dunlop_d211_front_initial"]
    a = mf62_steady(p, 1500.0, 0.3, 0.1, 0.0, 20.0)["fy"]
    b = mf62_steady(p, 1500.0, 0.3, -0.1, 0.0, 20.0)["fy"]
    assert abs(a + b) > 1.0


@pytest.mark.parametrize("name", THESIS_TYRES)
def test_zero_camber_zero_slip_gives_zero_lateral(name):
    out = mf62_steady(TYRES[name], np.linspace(100, 5000, 20), 0.0, 0.0, 0.0, 30.0)
    assert np.all(out["fy"] == 0.0) and np.all(out["mz"] == 0.0)


def test_iso_signs_of_the_thesis_tyres():
    """ISO-W: alpha > 0 -> Fy < 0; gamma > 0 (lean right) -> camber thrust Fy < 0; braking Fx < 0."""
    for name, params in TYRES.items():
        assert mf62_steady(params, 1500.0, 0.0, 0.05, 0.0, 30.0)["fy"] < 0, name
        assert mf62_steady(params, 1500.0, 0.0, 0.0, 0.5, 30.0)["fy"] < 0, name
        assert mf62_steady(params, 1500.0, -0.1, 0.0, 0.0, 30.0)["fx"] < 0, name
        assert mf62_steady(params, 1500.0, 0.0, 0.05, 0.0, 30.0)["mz"] > 0, name   # aligning: back to heading


def test_wheel_in_the_air_and_standstill():
    params = TYRES["dunlop_d211_rear_tuned"]
    air = mf62_steady(params, [-50.0, 0.0], 0.2, 0.1, 0.6, 20.0)
    for key in ("fx", "fy", "mx", "my", "mz", "sigmax", "sigmay"):
        assert np.all(air[key] == 0.0), key
    still = mf62_steady(params, 1500.0, 0.0, 0.2, 0.6, 0.0)
    assert all(np.isfinite(v).all() for v in still.values())
    assert still["fx"] == 0.0 and still["my"] == 0.0
