"""The numba scalar path and the vectorised path are the same model (every output, every mode)."""
from __future__ import annotations

import zlib

import numpy as np
import pytest

from observer.tyre.mf62 import mf62_steady
from observer.tyre.mf62_scalar import tyre_scalar, tyre_scalar_mode

from .conftest import DATA, THESIS_TYRES, thesis_tyre
from observer.tyre.params import load_tir

KEYS = ("fx", "fy", "mx", "my", "mz", "kxk", "kya", "sigmax", "sigmay", "mux", "muy", "t", "mzr", "re")


def _random_inputs(rng, n):
    fz = rng.uniform(-500, 6000, n)
    fz[:5] = [0.0, -1.0, 1e-9, 3000.0, 1500.0]
    kappa = rng.uniform(-1.2, 1.2, n)
    alpha = rng.uniform(-0.6, 0.6, n)
    gamma = rng.uniform(-1.05, 1.05, n)
    vx = rng.uniform(-40, 60, n)
    vx[5:12] = [0.0, 0.3, -0.3, 1.0, -1.0, 0.999, 1e-12]     # low-speed model and Vx -> 0
    pressure = rng.uniform(0, 3.2e5, n)
    return fz, kappa, alpha, gamma, vx, pressure


@pytest.mark.parametrize("name", THESIS_TYRES + ("mfeval61",))
@pytest.mark.parametrize("mode", [121, 221, 111])
def test_scalar_equals_vectorised(name, mode):
    params = load_tir(DATA / "MagicFormula61_Parameters.tir") if name == "mfeval61" else thesis_tyre(name)
    rng = np.random.default_rng(zlib.crc32(f"{name}{mode}".encode()))
    inputs = _random_inputs(rng, 300)
    vec = mf62_steady(params, *inputs, mode=mode)
    pvec = params.to_vector()
    limits, star = mode // 100 == 1, (mode // 10) % 10 == 2
    rows = np.array([tyre_scalar_mode(pvec, *pt, limits, star) for pt in zip(*inputs)])
    for j, key in enumerate(KEYS):
        ref = vec[key]
        scale = max(np.max(np.abs(ref)), 1e-12)
        tol = 1e-8 if key == "re" else 1e-11
        np.testing.assert_allclose(rows[:, j], ref, rtol=0, atol=tol * scale, err_msg=f"{name} mode {mode} {key}")


def test_tyre_scalar_is_mode_121_subset():
    params = thesis_tyre("dunlop_d211_rear_tuned")
    pvec = params.to_vector()
    full = tyre_scalar_mode(pvec, 1800.0, 0.08, -0.03, 0.8, 35.0, 0.0, True, True)
    short = tyre_scalar(pvec, 1800.0, 0.08, -0.03, 0.8, 35.0, 0.0)
    assert short == (full[0], full[1], full[2], full[3], full[4], full[7], full[8], full[13])


def test_both_mx_forms_in_scalar_and_vector():
    base = load_tir(DATA / "MagicFormula61_Parameters.tir").replace(QSX12=0.3, QSX13=0.02, QSX14=0.1)
    rng = np.random.default_rng(7)
    inputs = _random_inputs(rng, 100)
    for form in ("GENERAL", "MOTORCYCLE"):
        params = base.replace(MX_FORM=form)
        vec = mf62_steady(params, *inputs, mode=221)["mx"]
        pvec = params.to_vector()
        sc = np.array([tyre_scalar_mode(pvec, *pt, False, True)[2] for pt in zip(*inputs)])
        np.testing.assert_allclose(sc, vec, rtol=0, atol=1e-11 * np.max(np.abs(vec)))


def test_index_constants_match_the_layout():
    import observer.tyre.mf62_scalar as sc
    from observer.tyre.params import IDX
    consts = {k[2:]: v for k, v in vars(sc).items() if k.startswith("I_")}
    assert consts == IDX
