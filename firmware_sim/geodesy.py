"""WGS84 geodetic <-> local ENU (east, north, up) conversion about a fixed origin.

The track's local frame is ENU at the GPS origin: x east, y north, z up (m). The conversion is exact
(geodetic -> ECEF -> rotation into the origin's tangent frame), not a flat-earth approximation, so it
stays right for any track size. The inverse uses Bowring's closed form followed by two fixed-point
refinements (error far below 1 mm for points near the surface).

    ECEF:  X = (N + h) cos(lat) cos(lon),  Y = (N + h) cos(lat) sin(lon),  Z = (N (1 - e^2) + h) sin(lat)
           N = a / sqrt(1 - e^2 sin^2(lat))
    ENU:   [e, n, u] = R(lat0, lon0) (P - P0)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# WGS84 ellipsoid (NIMA TR8350.2): a physical definition, not a tunable parameter.
WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


def geodetic_to_ecef(lat_deg, lon_deg, alt_m):
    lat = np.radians(lat_deg)
    lon = np.radians(lon_deg)
    sl, cl = np.sin(lat), np.cos(lat)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sl * sl)
    x = (n + alt_m) * cl * np.cos(lon)
    y = (n + alt_m) * cl * np.sin(lon)
    z = (n * (1.0 - WGS84_E2) + alt_m) * sl
    return x, y, z


def ecef_to_geodetic(x, y, z):
    """ECEF (m) -> (lat_deg, lon_deg, alt_m). Bowring initial value, two refinements."""
    x, y, z = (np.asarray(v, dtype=float) for v in (x, y, z))
    b = WGS84_A_M * (1.0 - WGS84_F)
    ep2 = (WGS84_A_M ** 2 - b ** 2) / b ** 2
    p = np.hypot(x, y)
    th = np.arctan2(z * WGS84_A_M, p * b)
    lat = np.arctan2(z + ep2 * b * np.sin(th) ** 3, p - WGS84_E2 * WGS84_A_M * np.cos(th) ** 3)
    for _ in range(2):
        n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
        alt = p / np.cos(lat) - n
        lat = np.arctan2(z, p * (1.0 - WGS84_E2 * n / (n + alt)))
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    alt = p / np.cos(lat) - n
    lon = np.arctan2(y, x)
    return np.degrees(lat), np.degrees(lon), alt


@dataclass(frozen=True)
class GeoOrigin:
    """The geodetic position of the local ENU origin (the track's (0, 0, 0))."""

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0

    def _rotation(self) -> np.ndarray:
        lat, lon = np.radians(self.lat_deg), np.radians(self.lon_deg)
        sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
        return np.array([[-so, co, 0.0],
                         [-sl * co, -sl * so, cl],
                         [cl * co, cl * so, sl]])

    def enu_to_geodetic(self, x_m, y_m, z_m=0.0):
        """Local east/north/up (m) -> (lat_deg, lon_deg, alt_m); arrays broadcast."""
        x_m, y_m, z_m = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x_m, y_m, z_m)))
        r = self._rotation()
        x0, y0, z0 = geodetic_to_ecef(self.lat_deg, self.lon_deg, self.alt_m)
        d = np.stack([x_m, y_m, z_m], axis=-1) @ r  # R^T applied to each row
        return ecef_to_geodetic(x0 + d[..., 0], y0 + d[..., 1], z0 + d[..., 2])

    def geodetic_to_enu(self, lat_deg, lon_deg, alt_m=None):
        """(lat_deg, lon_deg[, alt_m]) -> local (x east, y north, z up) in m."""
        if alt_m is None:
            alt_m = self.alt_m
        lat_deg, lon_deg, alt_m = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                        for v in (lat_deg, lon_deg, alt_m)))
        x, y, z = geodetic_to_ecef(lat_deg, lon_deg, alt_m)
        x0, y0, z0 = geodetic_to_ecef(self.lat_deg, self.lon_deg, self.alt_m)
        d = np.stack([x - x0, y - y0, z - z0], axis=-1) @ self._rotation().T
        return d[..., 0], d[..., 1], d[..., 2]
