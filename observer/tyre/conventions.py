"""Tyre sign conventions: the one statement for ``observer/tyre``, and the adapted-SAE boundary.

ISO-W (the convention of every function in ``observer/tyre``, MF-Tyre/MF-Swift and MFeval)
----------------------------------------------------------------------------------------------
Axes of the contact frame C: origin at the contact point, x along the wheel heading in the road
plane, z up along the road normal, y = z cross x (to the left). Forces and moments are those the
road applies to the tyre, in C.

* ``fz`` > 0 when the tyre is loaded (it pushes the tyre up, +z). ``fz <= 0`` is a wheel in the air.
* slip ratio ``kappa = -Vsx / |Vx|`` (eq. 5.3): > 0 driving, -1 locked wheel. Fx > 0 forward.
* slip angle ``alpha``: angle from the wheel heading to the contact-point velocity, positive about
  +z (the contact point moves to the left): ``tan(alpha) = Vcy / |Vx|``. Positive alpha gives
  negative Fy (Kya < 0, PKY1 < 0).
* inclination (camber) ``gamma``: rotation of the wheel plane about +x: positive when the top of
  the wheel leans to its right (the same sense as the vehicle roll angle of ARCHITECTURE.md, ISO
  8855). Positive gamma gives camber thrust to the right, Fy < 0 (Kyg0 < 0, PKY6 < 0).
  A bike in a right-hand turn: gamma > 0, alpha > 0 at both wheels, Fy < 0.
* Mx, My, Mz about +x, +y, +z of C. Rolling resistance My < 0 when rolling forward;
  Mz > 0 turns the wheel to the left.

Pacejka's adapted SAE (the thesis, 5.1 and Fig. 5.1)
---------------------------------------------------
SAE J670 axes (x forward, y right, z down) with the slip angle and Fz reversed: Fz > 0 upward
(compression), slip angle positive when the contact point moves to the left, as in ISO-W.
The two frames differ by a half-turn about x, so:

    alpha, kappa, gamma, Fz, Fx, Mx   are the same numbers;
    Fy, My, Mz                        change sign.

A parameter set written for the adapted-SAE outputs converts to ISO-W by negating the coefficients
that set the sign of Fy or Mz without multiplying Fy itself (``ADAPTED_SAE_NEGATED``); the map is
its own inverse. The thesis's Fy tables (5.2, 5.4, 5.5) are *already* ISO-W signed: its pKy1 and
pKy6 are Sharp's adapted-SAE values negated ("Value from 120/70 tyre, negated"), and its PVY3 < 0
agrees (camber thrust toward the lean). ``configs/tyres/*.tir`` therefore use them as printed; the
Sharp 2004 coefficient they borrow for the residual moment's B factor (QBZ10) was converted with
``ADAPTED_SAE_NEGATED``, and the residual-moment coefficients QDZ8..QDZ11 are 0 (thesis 5.2.10: Mz is the
pneumatic-trail moment only; the files' comments keep Sharp's ISO-W-signed values).
"""
from __future__ import annotations

import numpy as np

from observer.tyre.params import TyreParams

# Coefficients negated between adapted SAE and ISO-W (alpha, gamma, kappa unchanged; Fy, Mz flip):
ADAPTED_SAE_NEGATED: tuple[str, ...] = (
    "PKY1",                            # Kya (cornering stiffness) sign
    "PKY6", "PKY7",                    # Kyg0 (camber stiffness) sign
    "PVY1", "PVY2", "PVY3", "PVY4",    # vertical shifts of Fy (SVy, SVyg)
    "RVY1", "RVY2", "RVY3",            # kappa-induced side force DVyk
    "QSX3", "QSX9", "QSX13", "QSX14",  # Mx terms linear in Fy (Mx itself does not flip)
    "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11",  # residual moment Dr
    "QBZ10",                           # Br = QBZ9 + QBZ10 By Cy: By flips with Kya
    "SSZ1", "SSZ3", "SSZ4",            # s of s*Fx (SSZ2 multiplies Fy, which flips)
)


def convert_params_adapted_sae_iso(params: TyreParams) -> TyreParams:
    """Convert a parameter set between adapted SAE and ISO-W (an involution: use it either way).

    Only the Fx/Fy/Mx/Mz coefficient signs change; My's sign is fixed by the (ISO-W, eq. A48)
    equation itself, so a rolling-resistance set needs no change.
    """
    return params.replace(**{k: -params[k] for k in ADAPTED_SAE_NEGATED})


def inputs_adapted_sae_to_iso(fz, kappa, alpha, gamma):
    """Tyre inputs in adapted SAE -> ISO-W: the same numbers (see module docstring)."""
    return fz, kappa, alpha, gamma


def outputs_adapted_sae_iso(fx, fy, mx, my, mz):
    """Forces/moments between adapted SAE and ISO-W (either direction): Fy, My, Mz change sign."""
    return fx, -np.asarray(fy), mx, -np.asarray(my), -np.asarray(mz)
