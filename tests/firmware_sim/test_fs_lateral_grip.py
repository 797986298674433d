"""tyre_lateral_grip (firmware_sim.effects.lateral_grip_scaling): the tyre's whole lateral force is scaled.

On the camber-dominated tuned D211 front the session-2 definition (LMUY, LKY x s) gave MORE force at zero
slip for a grip of 0.9 (-1092 -> -1148 N at Fz 1434 N, gamma 0.9 rad: SHy of 4.E27 grows as LKY falls).
The definition now scales Fy(alpha, gamma, Fz, kappa) by s, the camber force included.
"""
import numpy as np
import pytest

from firmware_sim.effects import EffectError, lateral_grip_scaling, parse_effects, plant_modifications
from observer.config import config_path
from observer.tyre.mf62 import mf62_steady
from observer.tyre.params import load_tir

# the operating range of a nutts_like lap in corners (|roll| > 0.3 rad, clean 2-lap seed 1, truth):
# front Fz 600-2000 N, slip angle -0.36..0.46 deg (5-95 %), camber 36-54 deg; rear slip to 1.1 deg
FZ = np.array([600.0, 1000.0, 1434.0, 2000.0])
ALPHA = np.radians([-0.4, 0.0, 0.12, 0.46, 1.1, 3.0])
GAMMA = np.radians([0.0, 20.0, 36.0, 45.0, 54.0])
KAPPA = np.array([-0.05, 0.0, 0.03])


def _scaled(tp, s):
    return tp.replace(**{k: f * tp[k] for k, f in lateral_grip_scaling(s).items()})


@pytest.mark.parametrize("wheel", ["front", "rear"])
@pytest.mark.parametrize("s", [0.7, 0.9, 1.5])
def test_lateral_force_scales_by_s_over_the_lap_range(wheel, s):
    tp = load_tir(config_path("tyres", f"dunlop_d211_{wheel}_tuned.tir"))
    fz, a, g, k = (x.ravel() for x in np.meshgrid(FZ, ALPHA, GAMMA, KAPPA, indexing="ij"))
    r0 = mf62_steady(tp, fz, k, a, g, 30.0, mode=121)
    r1 = mf62_steady(_scaled(tp, s), fz, k, a, g, 30.0, mode=121)
    np.testing.assert_allclose(r1["fy"], s * r0["fy"], rtol=1e-7, atol=1e-6)   # MFeval eps in 4.E27
    np.testing.assert_allclose(r1["fx"], r0["fx"], rtol=1e-12)          # longitudinal force untouched
    np.testing.assert_allclose(r1["kya"], s * r0["kya"], rtol=1e-12)    # cornering stiffness x s


def test_zero_slip_camber_force_drops_with_grip():
    """The case that broke the old definition: front, zero slip, 45 deg of camber."""
    tp = load_tir(config_path("tyres", "dunlop_d211_front_tuned.tir"))
    f = [float(mf62_steady(_scaled(tp, s), 1434.0, 0.0, 0.0, np.radians(45.0), 30.0, mode=121)["fy"])
         for s in (1.0, 0.9)]
    assert f[0] == pytest.approx(-970.69, abs=0.05)
    assert f[1] == pytest.approx(0.9 * f[0], rel=1e-9)                   # -873.6 N: 10 % less
    old = tp.replace(LMUY=0.9, LKY=0.9)                                   # session-2 definition, for the record
    assert abs(float(mf62_steady(old, 1434.0, 0.0, 0.0, np.radians(45.0), 30.0, mode=121)["fy"])) > abs(f[0])


def test_effect_collects_the_scaling_and_rejects_nonpositive():
    m = plant_modifications(parse_effects(["tyre_lateral_grip:wheel=front,scale=0.9"]))
    assert m.tyre_scaling["front"] == pytest.approx(lateral_grip_scaling(0.9))
    assert m.tyre_scaling["rear"] == pytest.approx(lateral_grip_scaling(1.0))
    with pytest.raises(EffectError):
        lateral_grip_scaling(0.0)
