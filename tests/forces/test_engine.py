"""Engine map and drive line (4.7, Table 6.1, 6.6.3)."""

import numpy as np
import pytest

from observer.forces.engine import RPM_PER_RADPS


def test_gear_ratio_products(bike):
    g = bike.gearbox
    assert g.primary_ratio == pytest.approx(76 / 36)
    assert g.final_ratio == pytest.approx(3.0)
    expect = [32 / 12, 31 / 16, 29 / 18, 31 / 22, 29 / 23, 28 / 24]
    for i, r in enumerate(expect, start=1):
        assert g.gear_ratio(i) == pytest.approx(r)
        assert g.overall_ratio(i) == pytest.approx(76 / 36 * r * 42 / 14)
    assert g.overall_ratio(4) == pytest.approx(8.92424, abs=1e-4)
    assert np.all(np.diff(g.overall_ratios()[1:]) < 0)      # 1st lowest (largest ratio)
    with pytest.raises(ValueError):
        g.overall_ratio(7)


def test_rpm_wheel_speed_mapping_round_trip(bike):
    g = bike.gearbox
    w = g.wheel_radps_from_rpm(14000.0, 4)
    assert w == pytest.approx(14000 / RPM_PER_RADPS / 8.92424, rel=1e-4)
    assert float(g.engine_rpm_from_wheel(w, 4)) == pytest.approx(14000.0)
    # 4th-gear coast-down start: 14,000 rpm is ~52 m/s at the rolling radius
    print(f"14,000 rpm in 4th: {w * bike.rolling_radius_rear_m:.1f} m/s")
    assert w * bike.rolling_radius_rear_m == pytest.approx(51.9, abs=0.3)


def test_wot_versus_closed_throttle(bike):
    e = bike.engine
    for rpm in (4000.0, 8000.0, 11000.0, 14000.0):
        wot, closed = e.torque_nm(rpm, 1.0), e.torque_nm(rpm, 0.0)
        assert wot == pytest.approx(float(np.interp(rpm, e.wot_rpm, e.wot_torque_nm)))
        assert closed == pytest.approx(float(e.closed_torque_nm_at(rpm)))
        assert closed < 0 < wot
    # closed throttle is linear in rpm through its end points, also below 4,000 (coast-down to 3,000)
    c = [e.torque_nm(r, 0.0) for r in (3000.0, 4000.0, 9750.0, 15500.0)]
    assert c[1] == pytest.approx(-7.0) and c[3] == pytest.approx(-19.0)
    assert c[2] == pytest.approx(-13.0)
    assert c[0] == pytest.approx(-7.0 + 12.0 / 11500 * 1000)
    # peak power near Honda's 86 kW at 13,000 rpm
    assert e.torque_nm(13000.0, 1.0) * 13000 / RPM_PER_RADPS / 1000 == pytest.approx(86.0, abs=1.0)


def test_part_throttle_interpolates_between_closed_and_wot(bike):
    e = bike.engine
    rpm = 10000.0
    ts = [e.torque_nm(rpm, th) for th in np.linspace(0, 1, 21)]
    assert np.all(np.diff(ts) >= 0)
    f = float(np.interp(0.3, e.throttle, e.torque_fraction))
    lo, hi = e.torque_nm(rpm, 0.0), e.torque_nm(rpm, 1.0)
    assert e.torque_nm(rpm, 0.3) == pytest.approx(lo + f * (hi - lo))
    assert e.torque_nm(rpm, 1.7) == pytest.approx(hi)       # throttle clipped to 0..1


def test_rev_limiter_cuts_to_closed_throttle(bike):
    e = bike.engine
    assert e.torque_nm(e.limiter_rpm + 10, 1.0) == pytest.approx(float(e.closed_torque_nm_at(e.limiter_rpm + 10)))
