"""Track geometry: exact clothoids, closure, continuity, projection, elevation, GPS conversion."""
import textwrap

import numpy as np
import pytest

from firmware_sim.geodesy import GeoOrigin
from firmware_sim.track import TrackClosureError, _displacement, _displacement_quadrature, load_track
from observer.config import ConfigError


@pytest.fixture(scope="module")
def track():
    return load_track("nutts_like")


@pytest.mark.parametrize("theta0,k0,c", [(0.0, 0.0, 1e-3), (0.7, 0.02, -1e-3), (-2.0, -0.03, 5e-4),
                                         (1.0, 1 / 30, (1 / 50 - 1 / 30) / 20), (0.3, 0.01, -4e-3)])
def test_fresnel_clothoid_matches_quadrature(theta0, k0, c):
    sigma = np.linspace(0.0, 25.0, 11)
    dx, dy = _displacement(sigma, theta0, k0, c)
    # independent: fine composite Simpson on the heading integral
    for s, x, y in zip(sigma[1:], dx[1:], dy[1:]):
        t = np.linspace(0.0, s, 2001)
        th = theta0 + k0 * t + 0.5 * c * t * t
        from scipy.integrate import simpson
        assert x == pytest.approx(simpson(np.cos(th), x=t), abs=1e-9)
        assert y == pytest.approx(simpson(np.sin(th), x=t), abs=1e-9)
    qx, qy = _displacement_quadrature(sigma, theta0, k0, c)
    np.testing.assert_allclose(dx, qx, atol=1e-9)
    np.testing.assert_allclose(dy, qy, atol=1e-9)


def test_default_track_closes_and_is_continuous(track):
    # position, heading and curvature continuous at every join, and around the lap
    segs = track.segments
    for a, b in zip(segs, segs[1:] + segs[:1]):
        dx, dy = a.displacement(np.array([a.length_m]))
        end = np.array([a.x0_m + dx[0], a.y0_m + dy[0]])
        assert np.hypot(*(end - [b.x0_m, b.y0_m])) < 0.05
        assert np.cos(a.heading(a.length_m) - b.theta0_rad) == pytest.approx(1.0, abs=1e-9)
        if a.kind == "clothoid" or b.kind == "clothoid":
            assert a.k1_per_m == pytest.approx(b.k0_per_m, abs=1e-12)
    # sampled: curvature has no jumps larger than its slope allows on the clothoid track
    s = np.linspace(0, track.length_m, 20001)
    k = track.curvature(s)
    assert np.max(np.abs(np.diff(k))) < 2e-3 * (s[1] - s[0]) * 100
    x, y = track.position(s)
    step = np.hypot(np.diff(x), np.diff(y))
    np.testing.assert_allclose(step, s[1] - s[0], rtol=1e-4)
    assert abs(track.heading(track.length_m - 1e-9) - track.heading(0.0)) == pytest.approx(2 * np.pi, abs=1e-3)


def test_default_track_shape(track):
    assert 900 < track.length_m < 1400
    assert np.min(1 / np.maximum(np.abs(track.curvature(np.linspace(0, track.length_m, 5000))), 1e-9)) \
        == pytest.approx(17.0, rel=1e-3)
    assert track.elevation is None and track.grade(100.0) == 0.0


def _write(tmp_path, body):
    p = tmp_path / "t.yaml"
    p.write_text(textwrap.dedent(body))
    return p


HEADER = """\
name: test
gps_origin: {lat_deg: 53.0, lon_deg: -6.0}
width_m: 8
"""


def test_open_track_is_rejected_with_the_gap(tmp_path):
    p = _write(tmp_path, HEADER + """\
segments:
  - {type: straight, length_m: 100}
  - {type: arc, radius_m: 20, angle_deg: 180, turn: left}
  - {type: straight, length_m: 90}
  - {type: arc, radius_m: 20, angle_deg: 180, turn: left}
""")
    with pytest.raises(TrackClosureError, match=r"gap 10\.000 m \(tolerance 0\.05 m\)"):
        load_track(p)


def test_auto_straights_close_a_track(tmp_path):
    p = _write(tmp_path, HEADER + """\
segments:
  - {type: straight, length_m: auto}
  - {type: clothoid, length_m: 10, turn: left, end_radius_m: 20}
  - {type: arc, radius_m: 20, angle_deg: 61.35211, turn: left}
  - {type: clothoid, length_m: 10}
  - {type: straight, length_m: auto}
  - {type: arc, radius_m: 60, angle_deg: 270, turn: left}
""")
    t = load_track(p)
    assert t.length_m > 0
    assert t.segments[0].length_m > 0 and t.segments[4].length_m > 0


def test_bad_track_inputs(tmp_path):
    p = _write(tmp_path, HEADER + "segments:\n  - {type: straight, length_m: auto}\n  - {type: arc, radius_m: 10, angle_deg: 360, turn: left}\n")
    with pytest.raises(ConfigError, match="two straights with length_m: auto"):
        load_track(p)
    p = _write(tmp_path, HEADER + "segments:\n  - {type: spiral, length_m: 3}\n")
    with pytest.raises(ConfigError, match=r"segments\[0\]\.type"):
        load_track(p)
    p = _write(tmp_path, HEADER + "segments:\n  - {type: arc, radius_m: -3, angle_deg: 360, turn: left}\n")
    with pytest.raises(ConfigError, match=r"segments\[0\]\.radius_m"):
        load_track(p)


def test_projection_round_trip(track):
    rng = np.random.default_rng(3)
    s = rng.uniform(0, track.length_m, 300)
    lat = rng.uniform(-4.0, 4.0, 300)
    x, y = track.lateral_to_xy(s, lat)
    s2, lat2 = track.project(x, y)
    ds = (s2 - s + track.length_m / 2) % track.length_m - track.length_m / 2
    np.testing.assert_allclose(ds, 0, atol=1e-6)
    np.testing.assert_allclose(lat2, lat, atol=1e-6)
    # a right-hand bend: kappa < 0, and the left of travel is the outside
    assert track.curvature(480.0) < 0


def test_elevation_profile_and_grade(track):
    t = track.with_elevation("nutts_8m")
    s = np.linspace(0, t.length_m, 4001)
    z = t.elevation_m(s)
    assert 7.5 < np.ptp(z) < 9.0
    assert z[0] == pytest.approx(z[-1], abs=1e-9)                  # periodic
    num = np.gradient(z, s)
    np.testing.assert_allclose(t.grade(s[1:-1]), num[1:-1], atol=2e-4)
    with pytest.raises(ValueError, match="no elevation profile 'alps'"):
        track.with_elevation("alps")


def test_gps_conversion_round_trip(track):
    x = np.array([0.0, 350.0, -420.0, 12.5])
    y = np.array([0.0, -200.0, 610.0, 3.0])
    lat, lon, alt = track.to_geodetic(x, y)
    assert lat[0] == pytest.approx(54.6325, abs=1e-12) and lon[0] == pytest.approx(-6.1495, abs=1e-12)
    x2, y2, z2 = track.from_geodetic(lat, lon, alt)
    np.testing.assert_allclose(x2, x, atol=1e-6)
    np.testing.assert_allclose(y2, y, atol=1e-6)
    # 1 deg of latitude at 54.6 N is about 111.3 km (WGS84 meridian arc)
    o = GeoOrigin(54.0, -6.0)
    _, yn, _ = o.geodetic_to_enu(55.0, -6.0, 0.0)
    assert yn == pytest.approx(111_300, rel=2e-3)
