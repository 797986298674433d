"""Aero drag/lift, mechanical drag split, wheel-inertia share, coast-down consistency (4.5.5)."""
import pytest

from observer.forces.aero import aero_forces, mechanical_drag_force_n, wheel_drag_torques

M = 270.0


def test_drag_at_60_mps(bike):
    p = bike.aero.as_array()
    lift, drag = aero_forces(60.0, p)
    assert drag == pytest.approx(0.5 * 1.235 * 0.4078 * 60.0 ** 2)      # 906.6 N
    assert drag == pytest.approx(906.6, abs=0.1)
    assert lift == pytest.approx(0.5 * 1.235 * bike.aero.cla_m2 * 3600.0)
    # reversing: drag changes sign (still opposes motion), lift does not
    l2, d2 = aero_forces(-60.0, p)
    assert d2 == pytest.approx(-drag) and l2 == pytest.approx(lift)


def test_cda_reproduces_the_fit_p(bike):
    # eq. 4.6: 0.5 rho CdA = -m p, with the bike file's rho, CdA, mass and fit p
    a = bike.aero
    assert 0.5 * a.rho_kgpm3 * a.cda_m2 == pytest.approx(-bike.total_mass_kg * a.coast_p_per_m, rel=1e-3)
    assert (a.rho_kgpm3, a.cda_m2, a.coast_p_per_m) == (1.235, 0.4078, -932.95e-6)      # thesis 4.5.5, eq. 4.2


def test_mechanical_drag_and_its_split(bike):
    p = bike.aero.as_array()
    v = 30.0
    assert mechanical_drag_force_n(v, p) == pytest.approx(-0.7857 * v - 51.2)
    assert mechanical_drag_force_n(0.0, p) == 0.0
    assert mechanical_drag_force_n(-v, p) == pytest.approx(0.7857 * v + 51.2)
    rf, rr = bike.rolling_radius_front_m, bike.rolling_radius_rear_m
    no_inertia = p.copy()
    from observer.forces.aero import INERTIA_ON
    no_inertia[INERTIA_ON] = 0.0
    tf, tr = wheel_drag_torques(v / rf, v / rr, no_inertia)
    assert tf == pytest.approx(0.1 * (-0.7857 * v - 51.2) * rf)
    assert tr == pytest.approx(0.9 * (-0.7857 * v - 51.2) * rr)


def test_ks_are_minus_inverse_rolling_radius_squared(bike):
    assert -1.0 / bike.rolling_radius_front_m ** 2 == pytest.approx(-11.11, abs=0.01)
    assert -1.0 / bike.rolling_radius_rear_m ** 2 == pytest.approx(-10.02, abs=0.01)


@pytest.mark.parametrize("v", [10.0, 30.0, 60.0])
def test_freewheel_point_mass_with_wheel_inertia_reproduces_the_fit(bike, v):
    """Rolling without slip, the bike's longitudinal equation with the wheels' spin inertia is
    (m + If/Rf^2 + Ir/Rr^2) dv/dt = -Fdrag + Tf/Rf + Tr/Rr; with the wheel-inertia drag share on,
    it must give back a = p v^2 + q v + r exactly (4.5.5)."""
    p = bike.aero.as_array()
    rf, rr = bike.rolling_radius_front_m, bike.rolling_radius_rear_m
    i_f, i_r = bike.aero.spin_inertia_front_kgm2, bike.aero.spin_inertia_rear_kgm2     # the bike file's wheels
    assert bike.total_mass_kg == pytest.approx(M)
    _, drag = aero_forces(v, p)
    tf, tr = wheel_drag_torques(v / rf, v / rr, p)
    a = (-drag + tf / rf + tr / rr) / (M + i_f / rf ** 2 + i_r / rr ** 2)
    assert a == pytest.approx(-932.95e-6 * v * v - 2.91e-3 * v - 189.67e-3, rel=1e-3)
    # and without it the deceleration is ~4 % short, as 4.5.5's split implies
    from observer.forces.aero import INERTIA_ON
    p0 = p.copy()
    p0[INERTIA_ON] = 0.0
    tf0, tr0 = wheel_drag_torques(v / rf, v / rr, p0)
    a0 = (-drag + tf0 / rf + tr0 / rr) / (M + i_f / rf ** 2 + i_r / rr ** 2)
    assert a0 / a == pytest.approx(M / (M + i_f / rf ** 2 + i_r / rr ** 2), rel=1e-3)


def test_wheel_inertia_share_is_always_a_drag(bike):
    p = bike.aero.as_array()
    for v in (0.2, 1.0, 20.0, 70.0):
        tf, tr = wheel_drag_torques(v / 0.3, v / 0.316, p)
        assert tf < 0 and tr < 0
    assert wheel_drag_torques(0.0, 0.0, p) == (0.0, 0.0)
