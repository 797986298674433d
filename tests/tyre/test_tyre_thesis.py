"""Thesis checks (ch. 5): the D211 parameter sets, Fig. 5.7, camber thrust (5.2.6), both Mx forms (A.3)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from observer.tyre.mf62 import mf62_steady

from .conftest import DATA, thesis_tyre
from observer.tyre.params import load_tir


def slip_for_lateral_force(params, fz, gamma, fy_target, vx=20.0):
    """Smallest alpha in [0, 20 deg] with Fy(alpha) = fy_target (ISO-W: fy_target < 0 for gamma > 0)."""
    alphas = np.radians(np.linspace(0.0, 20.0, 401))
    f = mf62_steady(params, fz, 0.0, alphas, gamma, vx)["fy"] - fy_target
    i = int(np.argmax(np.sign(f[:-1]) != np.sign(f[1:])))
    assert np.sign(f[i]) != np.sign(f[i + 1]), "no crossing"
    return brentq(lambda a: mf62_steady(params, fz, 0.0, a, gamma, vx)["fy"] - fy_target, alphas[i], alphas[i + 1])


def test_tables_transcribed():
    fi, ft = thesis_tyre("dunlop_d211_front_initial"), thesis_tyre("dunlop_d211_front_tuned")
    ri, rt = thesis_tyre("dunlop_d211_rear_initial"), thesis_tyre("dunlop_d211_rear_tuned")
    assert (fi["PKX1"], fi["RBX2"], fi["PDX1"]) == (20.0, 8.0, 1.44)                     # Table 5.1
    assert (fi["PKY1"], fi["PKY6"], fi["PEY4"], fi["RBY1"]) == (-22.841, -0.69677, -3.998, 5.0)  # 5.2
    assert (ri["PKX1"], ri["PDX1"], ri["RBX2"]) == (25.94, 1.50, 11.354)                  # Table 5.3
    assert (ri["PKY1"], ri["PEY5"], ri["PKY6"]) == (-26.601, 2.0, -1.10)                  # Table 5.4
    assert (ft["PCY1"], ft["PDY1"], ft["PEY1"], ft["PEY2"], ft["PEY4"]) == (0.80, 1.671, -2.25, -1.60, -6.00)
    assert (ft["PKY1"], ft["PKY2"], ft["PKY6"], ft["PVY3"]) == (-50.0, 1.0, -0.90, -0.56)  # Table 5.5
    assert (rt["PKY2"], rt["PKY6"]) == (1.60, -0.75)
    assert rt["PKY1"] == ri["PKY1"] and ft["PKX1"] == fi["PKX1"]
    assert fi["UNLOADED_RADIUS"] == 0.3032 and ri["UNLOADED_RADIUS"] == 0.3204         # 5.5
    assert fi.mx_form == "MOTORCYCLE"


def test_fig_5_7_camber_reduces_slip_angle():
    """Fz 1500 N, Fy = Fz tan 50 deg: slip angle needed at 50 deg camber vs at 0 deg.

    Thesis (Fig. 5.7): 1.7 deg against 6.2 deg. With these files (Fz0 = 1100 N from Sharp 2004; the
    thesis does not state Fz0) the initial front set needs 2.31 and 4.89 deg, the tuned 0.51 and 2.12.
    """
    fz = 1500.0
    target = -fz * math.tan(math.radians(50))          # ISO-W: a right lean, gamma > 0, pushes to -y
    initial = thesis_tyre("dunlop_d211_front_initial")
    a50 = math.degrees(slip_for_lateral_force(initial, fz, math.radians(50), target))
    a0 = math.degrees(slip_for_lateral_force(initial, fz, 0.0, target))
    assert a50 == pytest.approx(2.31, abs=0.01) and a0 == pytest.approx(4.89, abs=0.01)
    assert 1.0 < a50 < 3.0 and 4.0 < a0 < 8.0            # within ~1.5 deg of the thesis's 1.7 and 6.2
    tuned = thesis_tyre("dunlop_d211_front_tuned")
    t50 = math.degrees(slip_for_lateral_force(tuned, fz, math.radians(50), target))
    t0 = math.degrees(slip_for_lateral_force(tuned, fz, 0.0, target))
    assert t50 < 0.5 * t0 and a50 < 0.5 * a0


def test_fig_5_7_reproduced_with_a_lighter_nominal_load():
    """The thesis's 6.2 deg at zero camber is what the initial set gives with Fz0 = 700 N."""
    p = thesis_tyre("dunlop_d211_front_initial").replace(FNOMIN=700.0)
    a0 = math.degrees(slip_for_lateral_force(p, 1500.0, 0.0, -1500.0 * math.tan(math.radians(50))))
    assert a0 == pytest.approx(6.2, abs=0.05)


@pytest.mark.parametrize("name", ["dunlop_d211_front_initial", "dunlop_d211_rear_tuned"])
def test_camber_thrust(name):
    """5.2.6: camber thrust isolated as Fy(gamma) - Fy(0); toward the lean, growing with camber."""
    params = thesis_tyre(name)
    cambers = np.radians([10, 20, 30, 40, 50, 60])
    thrust0 = (mf62_steady(params, 1500.0, 0.0, 0.0, cambers, 25.0)["fy"]
               - mf62_steady(params, 1500.0, 0.0, 0.0, 0.0, 25.0)["fy"])
    assert np.all(thrust0 < 0) and np.all(np.diff(thrust0) < 0)
    # at alpha = 0 the MF camber thrust is Kyg0 gamma* in the linear range: check at 1 deg
    g = math.radians(1.0)
    small = mf62_steady(params, 1500.0, 0.0, 0.0, g, 25.0)["fy"]
    fz0 = params["FNOMIN"]
    kyg0 = 1500.0 * (params["PKY6"] + params["PKY7"] * (1500.0 - fz0) / fz0)
    assert small == pytest.approx(kyg0 * math.sin(g), rel=0.02)
    # camber thrust also at a slip angle (the curves of Fig. 5.7 are shifted, not just offset)
    alphas = np.radians([-4.0, 2.0, 4.0])
    shifted = (mf62_steady(params, 1500.0, 0.0, alphas, math.radians(50), 25.0)["fy"]
               - mf62_steady(params, 1500.0, 0.0, alphas, 0.0, 25.0)["fy"])
    assert np.all(shifted < 0)


def test_mx_motorcycle_form_by_hand():
    """A.4: Mx = R0 LMX (Fy (QSX13 + QSX14 |gamma|) - Fz QSX12 gamma |gamma|)."""
    params = thesis_tyre("dunlop_d211_front_tuned").replace(QSX12=0.35, QSX13=-0.02, QSX14=0.15,
                                                            QSX2=1.0, QSX3=0.5)  # general-only terms ignored
    fz, gamma = 1500.0, math.radians(40)
    out = mf62_steady(params, fz, 0.02, 0.03, gamma, 30.0)
    r0 = params["UNLOADED_RADIUS"]
    expect = r0 * (out["fy"] * (-0.02 + 0.15 * abs(gamma)) - fz * 0.35 * gamma * abs(gamma))
    assert out["mx"] == pytest.approx(expect, rel=1e-12)
    general = mf62_steady(params, fz, 0.02, 0.03, gamma, 30.0, mx_form="GENERAL")["mx"]
    assert general != pytest.approx(expect, rel=1e-3)


def test_mx_forms_agree_without_general_terms():
    base = load_tir(DATA / "MagicFormula61_Parameters.tir")
    zeroed = base.replace(**{f"QSX{i}": 0.0 for i in range(1, 12)}, QSX12=0.3, QSX13=0.05, QSX14=0.1)
    args = (np.array([800.0, 4000.0, 9000.0]), 0.05, np.array([-0.1, 0.0, 0.2]), np.array([-0.5, 0.1, 0.9]), 20.0)
    g = mf62_steady(zeroed, *args, mode=221, mx_form="GENERAL")["mx"]
    m = mf62_steady(zeroed, *args, mode=221, mx_form="MOTORCYCLE")["mx"]
    np.testing.assert_allclose(g, m, rtol=1e-13)
    assert np.all(np.abs(m) > 1.0)


def test_rolling_resistance_and_aligning_moment_terms():
    """My (A.5, A48) and the s*Fx term of Mz (A.6) respond as written."""
    base = thesis_tyre("dunlop_d211_rear_initial")
    with_my = base.replace(QSY1=0.01, QSY7=1.0)
    my = mf62_steady(with_my, 1600.0, 0.0, 0.0, 0.0, 30.0)["my"]
    assert my == pytest.approx(-with_my["UNLOADED_RADIUS"] * 1600.0 * 0.01, rel=1e-9)   # Fz = Fz0
    with_s = base.replace(SSZ1=0.1)
    a = mf62_steady(with_s, 1600.0, 0.1, 0.02, 0.0, 30.0)
    b = mf62_steady(base, 1600.0, 0.1, 0.02, 0.0, 30.0)
    assert a["mz"] - b["mz"] == pytest.approx(0.1 * base["UNLOADED_RADIUS"] * b["fx"], rel=1e-9)
