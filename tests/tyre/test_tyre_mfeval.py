"""Acceptance: MFeval reference vectors (MF 6.1 and 6.2, useMode 221) on every point.

Tolerance from issue 3: |error| <= 1e-6 x the largest |value| of that output in the file.
"""
from __future__ import annotations

import numpy as np
import pytest

from observer.tyre.mf62 import mf62_steady
from observer.tyre.mf62_scalar import tyre_scalar_mode

# reference column -> (vectorised key, index in tyre_scalar_mode's tuple)
CHECKED = {"Fx": ("fx", 0), "Fy": ("fy", 1), "Mx": ("mx", 2), "My": ("my", 3), "Mz": ("mz", 4),
           "Kxk": ("kxk", 5), "Kya": ("kya", 6), "sigmax": ("sigmax", 7), "sigmay": ("sigmay", 8),
           "mux": ("mux", 9), "muy": ("muy", 10), "t": ("t", 11), "Mzr": ("mzr", 12)}
TOL = 1e-6


def _assert_close(name, got, ref, tol=TOL):
    scale = np.max(np.abs(ref))
    err = np.abs(got - ref)
    worst = int(np.argmax(err))
    assert np.all(err <= tol * scale), (
        f"{name}: point {worst} got {got[worst]!r}, MFeval {ref[worst]!r} (scale {scale:g})")


def _inputs(c):
    return c["fz"], c["kappa"], c["alpha"], c["gamma"], c["vx"], c["pressure"]


def test_vectorised_matches_mfeval(vectors):
    params, c = vectors
    out = mf62_steady(params, *_inputs(c), mode=221)
    for ref_name, (key, _) in CHECKED.items():
        _assert_close(ref_name, out[key], c[ref_name])
    _assert_close("Re", out["re"], c["Re"], tol=1e-8)


def test_scalar_matches_mfeval(vectors):
    params, c = vectors
    pvec = params.to_vector()
    rows = np.array([tyre_scalar_mode(pvec, *point, False, True) for point in zip(*_inputs(c))])
    for ref_name, (_, j) in CHECKED.items():
        _assert_close(ref_name, rows[:, j], c[ref_name])
    _assert_close("Re", rows[:, 13], c["Re"], tol=1e-8)


def test_vectors_exercise_combined_slip_and_camber(vectors):
    """The saved points cover what they are meant to check (else the test above proves little)."""
    _, c = vectors
    combined = (c["kappa"] != 0) & (c["alpha"] != 0)
    assert combined.sum() >= 4
    assert np.count_nonzero(c["gamma"]) >= 4
    assert len(c["fz"]) >= 12


@pytest.mark.parametrize("mode", [121, 221, 111, 211])
def test_modes_accepted(vectors, mode):
    params, c = vectors
    out = mf62_steady(params, *_inputs(c), mode=mode)
    assert np.all(np.isfinite(out["fy"]))


@pytest.mark.parametrize("mode", [122, 321, 231, 21])
def test_unsupported_mode_is_an_error(vectors, mode):
    params, c = vectors
    with pytest.raises(ValueError, match="mode"):
        mf62_steady(params, *_inputs(c), mode=mode)
