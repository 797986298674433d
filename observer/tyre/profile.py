"""Motorcycle tyre profile (thesis 5.5): contact-point position against camber, for contact migration
and loaded radius in the multibody model.

Wheel frame W (moves with the wheel, does not spin): origin at the wheel centre, x along the wheel
heading, y along the spin axis to the left, z in the wheel plane (up when the wheel is upright).
The contact point of the unloaded tyre at ISO-W camber gamma (conventions.py) is

    r_WP = (0, y(gamma), -z(gamma)),
    y(gamma) = b1 g^5 + b2 g^3 + b3 g            (5.18; odd; b3 < 0: leaning right, gamma > 0,
                                                   moves the contact to the right of the tread, y < 0)
    z(gamma) = c1 g^6 + c2 g^4 + c3 g^2 + c4     (5.19; even; c4 ~ R0)

and the cross-section contour is z = f(y) = a1 y^6 + a2 y^4 + a3 y^2 + a4 (5.17). The thesis writes
gamma = dz/dy at the contact point; the published y(gamma) fits tan(gamma) = dz/dy (within 1 deg up to
60 deg, tests/tyre/test_tyre_profile.py), the exact tangency condition.
With a vertical deflection d along the road normal (a model state) the loaded contact point is
r_WP + d (0, sin gamma, cos gamma), i.e. (0, y + d sin gamma, -(z - d cos gamma)): ``loaded_contact``. Coefficients
are in SI (m) and come from the .tir section [MC_PROFILE] (Tables 5.9, 5.10).

``TyreProfile.contact(gamma) -> (y_m, z_m)``, ``.contact_derivative(gamma) -> (dy/dg, dz/dg)``;
``profile_contact(coeffs, gamma)`` is the njit scalar form with ``coeffs = profile.to_vector()``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from observer.config import ConfigError
from observer.tyre.params import PROFILE_KEYS, TyreParams, load_tir


@dataclass(frozen=True)
class TyreProfile:
    a: tuple[float, float, float, float]   # z(y): y^6, y^4, y^2, 1
    b: tuple[float, float, float]          # y(gamma): g^5, g^3, g
    c: tuple[float, float, float, float]   # z(gamma): g^6, g^4, g^2, 1
    source: str = ""

    @classmethod
    def from_params(cls, params: TyreParams) -> "TyreProfile":
        vals = []
        for key in PROFILE_KEYS:
            v = params.get(key)
            if v is None or isinstance(v, str):
                raise ConfigError(params.path, f"[MC_PROFILE] {key}",
                                  "a number (tyre profile coefficient, thesis Tables 5.9/5.10)", v)
            vals.append(float(v))
        return cls(tuple(vals[0:4]), tuple(vals[4:7]), tuple(vals[7:11]), params.path)  # type: ignore[arg-type]

    @classmethod
    def from_tir(cls, path: str | Path) -> "TyreProfile":
        return cls.from_params(load_tir(path))

    def to_vector(self) -> np.ndarray:
        return np.array(self.a + self.b + self.c, dtype=np.float64)

    # -- contour in y ---------------------------------------------------------
    def z_of_y(self, y_m):
        """Radial distance of the contour from the wheel axis at lateral position y (5.17), m."""
        y2 = np.asarray(y_m, dtype=np.float64) ** 2
        a1, a2, a3, a4 = self.a
        return ((a1 * y2 + a2) * y2 + a3) * y2 + a4

    def slope_of_y(self, y_m):
        """dz/dy of the contour (the thesis's gamma at that point)."""
        y = np.asarray(y_m, dtype=np.float64)
        a1, a2, a3, _ = self.a
        return 6 * a1 * y ** 5 + 4 * a2 * y ** 3 + 2 * a3 * y

    # -- contact point against camber ---------------------------------------------
    def contact(self, gamma_rad):
        """(y_m, z_m) of the contact point in the wheel frame at camber gamma (5.18, 5.19)."""
        g = np.asarray(gamma_rad, dtype=np.float64)
        b1, b2, b3 = self.b
        c1, c2, c3, c4 = self.c
        g2 = g * g
        return ((b1 * g2 + b2) * g2 + b3) * g, ((c1 * g2 + c2) * g2 + c3) * g2 + c4

    def loaded_contact(self, gamma_rad, deflection_m):
        """(y_m, z_m) of the loaded contact point: the unloaded one moved by the tyre's vertical
        deflection (along the road normal, which is (0, sin g, cos g) in the wheel frame)."""
        g = np.asarray(gamma_rad, dtype=np.float64)
        y, z = self.contact(g)
        d = np.asarray(deflection_m, dtype=np.float64)
        return y + d * np.sin(g), z - d * np.cos(g)

    def contact_derivative(self, gamma_rad):
        """(dy/dgamma, dz/dgamma), m/rad: the contact point's migration rate, for velocities."""
        g = np.asarray(gamma_rad, dtype=np.float64)
        b1, b2, b3 = self.b
        c1, c2, c3, _ = self.c
        g2 = g * g
        return (5 * b1 * g2 + 3 * b2) * g2 + b3, ((6 * c1 * g2 + 4 * c2) * g2 + 2 * c3) * g


@njit(cache=True)
def profile_contact(coeffs, gamma):
    """Scalar (y, z, dy/dgamma, dz/dgamma) from ``TyreProfile.to_vector()`` coefficients."""
    b1, b2, b3 = coeffs[4], coeffs[5], coeffs[6]
    c1, c2, c3, c4 = coeffs[7], coeffs[8], coeffs[9], coeffs[10]
    g2 = gamma * gamma
    y = ((b1 * g2 + b2) * g2 + b3) * gamma
    z = ((c1 * g2 + c2) * g2 + c3) * g2 + c4
    dy = (5 * b1 * g2 + 3 * b2) * g2 + b3
    dz = ((6 * c1 * g2 + 4 * c2) * g2 + 2 * c3) * gamma
    return y, z, dy, dz
