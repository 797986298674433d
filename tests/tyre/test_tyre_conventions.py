"""The adapted-SAE <-> ISO-W boundary (conventions.py)."""
from __future__ import annotations

import numpy as np

from observer.tyre.conventions import (ADAPTED_SAE_NEGATED, convert_params_adapted_sae_iso,
                                       inputs_adapted_sae_to_iso, outputs_adapted_sae_iso)
from observer.tyre.mf62 import mf62_steady

from .conftest import DATA, thesis_tyre
from observer.tyre.params import load_tir


def _grid():
    rng = np.random.default_rng(3)
    n = 200
    return (rng.uniform(500, 9000, n), rng.uniform(-0.5, 0.5, n), rng.uniform(-0.3, 0.3, n),
            rng.uniform(-0.9, 0.9, n), rng.uniform(3, 50, n))


def test_converted_set_gives_mirrored_outputs():
    """Evaluate an ISO-W set and its adapted-SAE twin with the same equations: Fx, Mx equal; Fy, Mz flip.

    The MFeval car set has every coefficient non-zero, so a missing key in ADAPTED_SAE_NEGATED fails.
    """
    iso = load_tir(DATA / "MagicFormula61_Parameters.tir").replace(QSX12=0.2, QSX13=0.05, QSX14=0.3, SSZ1=0.02,
                                                                  SSZ2=0.03, SSZ3=0.1, SSZ4=0.05)
    sae = convert_params_adapted_sae_iso(iso)
    fz, kappa, alpha, gamma, vx = _grid()
    a = mf62_steady(iso, fz, kappa, alpha, gamma, vx, mode=221)
    b = mf62_steady(sae, *inputs_adapted_sae_to_iso(fz, kappa, alpha, gamma), vx, mode=221)
    fx, fy, mx, _, mz = outputs_adapted_sae_iso(b["fx"], b["fy"], b["mx"], b["my"], b["mz"])
    for key, got in (("fx", fx), ("fy", fy), ("mx", mx), ("mz", mz)):
        np.testing.assert_allclose(got, a[key], rtol=1e-10, atol=1e-9 * np.max(np.abs(a[key])), err_msg=key)
    np.testing.assert_allclose(-b["kya"], a["kya"], rtol=1e-12)
    # My: no coefficient changes (A48 fixes its sign), so the converted set gives the same ISO-W My;
    # outputs_adapted_sae_iso's My flip applies to an adapted-SAE *output*, not to this evaluation
    np.testing.assert_allclose(b["my"], a["my"], rtol=1e-12, atol=1e-12 * np.max(np.abs(a["my"])))


def test_conversion_is_an_involution():
    p = thesis_tyre("dunlop_d211_front_tuned")
    twice = convert_params_adapted_sae_iso(convert_params_adapted_sae_iso(p))
    assert (twice.to_vector() == p.to_vector()).all()
    once = convert_params_adapted_sae_iso(p)
    assert once["PKY1"] == 50.0 and once["PKY6"] == 0.90
    assert len(set(ADAPTED_SAE_NEGATED)) == len(ADAPTED_SAE_NEGATED)


def test_thesis_tables_are_iso_signed():
    """The thesis negated Sharp's (adapted-SAE) pKy1 and pKy6: its tables already are ISO-W (Sharp 22.841, 0.69677)."""
    p = thesis_tyre("dunlop_d211_front_initial")
    assert p["PKY1"] == -22.841 and p["PKY6"] == -0.69677
    out = mf62_steady(p, 1500.0, 0.0, np.array([0.05, 0.0]), np.array([0.0, 0.4]), 20.0)
    assert np.all(out["fy"] < 0)    # ISO-W: both slip and a right lean push to -y
