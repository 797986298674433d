"""Tyre profile (5.5, Tables 5.7-5.10)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from observer.config import ConfigError
from observer.tyre.profile import TyreProfile, profile_contact

from .conftest import DATA, thesis_tyre
from observer.tyre.params import load_tir

FRONT = TyreProfile.from_params(thesis_tyre("dunlop_d211_front_initial"))
REAR = TyreProfile.from_params(thesis_tyre("dunlop_d211_rear_tuned"))


def test_polynomial_reproduces_tables_5_7_and_5_8():
    """'Poly.' columns of Tables 5.7 and 5.8 (mm), from the Table 5.9/5.10 coefficients."""
    front_y = [0.0, 10.5, 14.5, 32.0, 35.5, 50.0, 54.0, 59.5]
    front_z = [303.5, 302.5, 301.6, 294.3, 292.0, 275.7, 268.0, 253.5]
    rear_y = [0.0, 4.0, 22.0, 26.0, 43.5, 46.0, 61.0, 64.0, 81.5, 82.0, 92.0]
    rear_z = [320.4, 320.3, 318.3, 317.5, 311.4, 310.2, 300.6, 298.2, 279.5, 278.9, 264.3]
    np.testing.assert_allclose(FRONT.z_of_y(np.array(front_y) / 1000) * 1000, front_z, atol=0.15)
    np.testing.assert_allclose(REAR.z_of_y(np.array(rear_y) / 1000) * 1000, rear_z, atol=0.15)


@pytest.mark.parametrize("prof", [FRONT, REAR])
def test_camber_polynomials_consistent_with_contour(prof):
    gam = np.radians(np.linspace(-60, 60, 121))
    y, z = prof.contact(gam)
    assert np.all(np.abs(prof.z_of_y(y) - z) < 2e-3)                     # same curve within 2 mm
    assert np.all(np.abs(np.arctan(prof.slope_of_y(y)) - gam) < math.radians(1.5))   # tangent at gamma
    assert np.all(np.sign(y[gam > 0]) == -1)                              # leaning right: contact to the right
    np.testing.assert_allclose(prof.contact(-gam)[0], -y)
    np.testing.assert_allclose(prof.contact(-gam)[1], z)


def test_heights_equal_near_50_deg():
    """5.5: front and rear contact heights are equal near 50 deg lean."""
    g = np.radians(np.linspace(30, 60, 301))
    diff = FRONT.contact(g)[1] - REAR.contact(g)[1]
    crossing = math.degrees(g[np.argmin(np.abs(diff))])
    assert 45 < crossing < 55


@pytest.mark.parametrize("prof", [FRONT, REAR])
def test_derivative_and_scalar(prof):
    g, h = 0.6, 1e-6
    dy, dz = prof.contact_derivative(g)
    y1, z1 = prof.contact(g + h)
    y0, z0 = prof.contact(g - h)
    assert dy == pytest.approx((y1 - y0) / (2 * h), rel=1e-6)
    assert dz == pytest.approx((z1 - z0) / (2 * h), rel=1e-6)
    y, z = prof.contact(g)
    assert profile_contact(prof.to_vector(), g) == pytest.approx((y, z, dy, dz), rel=1e-14)


def test_missing_profile_is_clear():
    with pytest.raises(ConfigError, match="PROFILE_A1"):
        TyreProfile.from_params(load_tir(DATA / "MagicFormula62_Parameters.tir"))


def test_loaded_contact_moves_along_the_road_normal():
    g, d = math.radians(45), 0.01
    y0, z0 = FRONT.contact(g)
    y1, z1 = FRONT.loaded_contact(g, d)
    # displacement in the wheel frame (y, -z) is d times the road normal (sin g, cos g)
    assert (y1 - y0, -z1 + z0) == pytest.approx((d * math.sin(g), d * math.cos(g)))
    assert FRONT.loaded_contact(0.0, d)[1] == pytest.approx(FRONT.contact(0.0)[1] - d)
