"""observer.model.tyre_law: the cambered tyre's longitudinal slip (rolling_slip)."""
import math

import numpy as np
import pytest

from observer.model import kane
from observer.model.tyre_law import rolling_slip, upright_radius


def test_rolling_slip_is_mf_kappa_upright():
    """Upright, contact under the centre: Vsx = Vx - Omega (z0 - q) and kappa = (Omega r_e - Vx)/|Vx|."""
    z0, q, re, vx, om = 0.3204, 0.007, 0.318, 20.0, 63.5
    vsx = vx - om * (z0 - q)
    assert rolling_slip(om, re, vsx, vx, z0, q, 0.0) == pytest.approx((om * re - vx) / vx, rel=1e-12)


def test_rolling_slip_free_rolling_on_the_profile_shoulder(moto):
    """50 deg camber: the wheel that rolls on its profile (contact point not sliding, Vsx = 0) has a small
    slip (r_e - rho_0 upright, the tread compression), not the ~-10 % that MF's upright r_e would give
    (rolling radius z(gamma) - q cos(gamma) well below z(0) - q)."""
    q = moto.q_reference()
    q[8] = math.radians(50.0)
    q[2] = q[3] = 0.006                          # tyre deflections
    u = np.zeros(11)
    u[6] = 20.0
    for w, side in enumerate(("front", "rear")):
        uu = u.copy()
        k = kane.kinematic_outputs(q, uu, moto)
        uu[4 + w] = 1.0
        k1 = kane.kinematic_outputs(q, uu, moto)
        s0, s1 = k[f"slip_vel_{side}_x"], k1[f"slip_vel_{side}_x"]
        uu[4 + w] = -s0 / (s1 - s0)             # rolling without sliding along the heading
        k = kane.kinematic_outputs(q, uu, moto)
        assert abs(k[f"slip_vel_{side}_x"]) < 1e-9
        om, vx, gam = k[f"spin_{side}_radps"], k[f"centre_vel_{side}_x"], k[f"camber_{side}_rad"]
        z0, defl = upright_radius(moto.p, w), q[2 + w]
        re = z0 - defl / 3.0                    # a typical MF r_e: between loaded and unloaded radius
        kappa = rolling_slip(om, re, 0.0, abs(vx), z0, defl, gam)
        assert kappa == pytest.approx(om * defl * (math.cos(gam) - 1.0 / 3.0) / abs(vx), rel=1e-9)
        assert abs(kappa) < 0.01
        old = (om * re - vx) / abs(vx)          # MF's upright r_e on the shoulder
        assert old > 0.03, (side, old)          # would push the bike while free rolling
