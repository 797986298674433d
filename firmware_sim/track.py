"""Race tracks: a closed centreline of straights, circular arcs and clothoids, with elevation.

Frame and signs (stated once): the track's local frame is ENU at the GPS origin, x east, y north,
z up (m). Heading theta is the direction of travel measured counter-clockwise from +x (east), rad.
Curvature kappa = d(theta)/ds is positive for a left-hand (counter-clockwise) bend, so a right-hand bend
has kappa < 0 (the same sense as yaw rate in ISO 8855: yaw rate = v kappa). Lateral offset is positive to
the LEFT of the direction of travel. Distance s runs from the start/finish line, 0 <= s < length.

Geometry of one segment (exact): curvature is linear in the local distance sigma,
kappa(sigma) = k0 + c sigma, c = (k1 - k0) / L (c = 0 for straights and arcs), so

    theta(sigma) = theta0 + k0 sigma + c sigma^2 / 2
    x + i y      = x0 + i y0 + int_0^sigma exp(i theta(t)) dt.

For c = 0 the integral is the arc (or straight) formula. For c != 0 completing the square gives the
Fresnel form (scipy.special.fresnel, C(u) + i S(u) = int_0^u exp(i pi t^2 / 2) dt):

    int_0^sigma exp(i theta) dt = sqrt(pi / c) exp(i (theta0 - k0^2 / (2 c))) [E(u1) - E(u0)],
    u0 = k0 / sqrt(pi c),  u1 = (sigma + k0 / c) sqrt(c / pi),   (c > 0; c < 0 by mirror symmetry)

which is exact; only when k0 / c is so large that the Fresnel arguments lose digits (a clothoid that is
nearly an arc) is a 20-point Gauss-Legendre quadrature used instead (error < 1e-9 m).

The YAML format is documented in configs/tracks/README.md. A track must close: the end of the last
segment must meet the start within ``closure_tolerance`` (default 0.05 m and 0.05 deg), else
``TrackClosureError`` states the gap. Up to two straights may have ``length_m: auto``; they are solved
(a 2x2 linear system) to close the position exactly.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial import cKDTree
from scipy.special import fresnel

from observer.config import ConfigError, ConfigNode, config_path, load_yaml
from firmware_sim.geodesy import GeoOrigin

DEFAULT_CLOSURE_POSITION_M = 0.05
DEFAULT_CLOSURE_HEADING_DEG = 0.05
_GL_X, _GL_W = np.polynomial.legendre.leggauss(20)


class TrackClosureError(ValueError):
    """The centreline does not return to its start within the closure tolerance."""


@dataclass(frozen=True)
class Segment:
    """One centreline piece; curvature kappa(sigma) = k0 + c sigma over 0 <= sigma <= length_m."""

    kind: str            # 'straight' | 'arc' | 'clothoid'
    length_m: float
    k0_per_m: float
    c_per_m2: float
    s0_m: float = 0.0
    x0_m: float = 0.0
    y0_m: float = 0.0
    theta0_rad: float = 0.0
    label: str = ""

    @property
    def k1_per_m(self) -> float:
        return self.k0_per_m + self.c_per_m2 * self.length_m

    def heading(self, sigma):
        return self.theta0_rad + self.k0_per_m * sigma + 0.5 * self.c_per_m2 * sigma * sigma

    def curvature(self, sigma):
        return self.k0_per_m + self.c_per_m2 * sigma

    def displacement(self, sigma) -> tuple[np.ndarray, np.ndarray]:
        """(dx, dy) from the segment start after local distance sigma (array)."""
        return _displacement(np.asarray(sigma, dtype=float), self.theta0_rad, self.k0_per_m, self.c_per_m2)


def _displacement(sigma: np.ndarray, theta0: float, k0: float, c: float):
    if c == 0.0:
        if abs(k0) * np.max(np.abs(sigma), initial=0.0) < 1e-9:
            return sigma * np.cos(theta0), sigma * np.sin(theta0)
        # arc: (exp(i(theta0 + k0 s)) - exp(i theta0)) / (i k0)
        return ((np.sin(theta0 + k0 * sigma) - np.sin(theta0)) / k0,
                (np.cos(theta0) - np.cos(theta0 + k0 * sigma)) / k0)
    if abs(k0 / c) * np.sqrt(abs(c) / np.pi) > 1e3:  # Fresnel arguments too large: quadrature
        return _displacement_quadrature(sigma, theta0, k0, c)
    if c < 0.0:  # mirror: the path with (-theta0, -k0, -c) is the reflection about the x axis
        dx, dy = _displacement(sigma, -theta0, -k0, -c)
        return dx, -dy
    scale = np.sqrt(np.pi / c)
    u0 = k0 / np.sqrt(np.pi * c)
    u1 = (sigma + k0 / c) * np.sqrt(c / np.pi)
    s1, c1 = fresnel(u1)
    s0, c0 = fresnel(u0)
    ph = theta0 - k0 * k0 / (2.0 * c)
    re, im = c1 - c0, s1 - s0
    return (scale * (np.cos(ph) * re - np.sin(ph) * im),
            scale * (np.sin(ph) * re + np.cos(ph) * im))


def _displacement_quadrature(sigma: np.ndarray, theta0: float, k0: float, c: float):
    sig = np.atleast_1d(sigma)
    t = 0.5 * (1.0 + _GL_X)[None, :] * sig[:, None]          # nodes on [0, sigma]
    th = theta0 + k0 * t + 0.5 * c * t * t
    w = 0.5 * _GL_W[None, :] * sig[:, None]
    dx, dy = np.sum(w * np.cos(th), axis=1), np.sum(w * np.sin(th), axis=1)
    return dx.reshape(np.shape(sigma)), dy.reshape(np.shape(sigma))


@dataclass
class ElevationProfile:
    """Road height z(s) along the centreline: a periodic cubic spline (z and grade continuous)."""

    s_m: np.ndarray
    z_m: np.ndarray
    length_m: float
    name: str = ""
    _spline: CubicSpline = field(init=False, repr=False)

    def __post_init__(self):
        s = np.append(self.s_m, self.length_m)
        z = np.append(self.z_m, self.z_m[0])
        self._spline = CubicSpline(s, z, bc_type="periodic")

    def z(self, s):
        return self._spline(np.mod(s, self.length_m))

    def grade(self, s):
        """dz/ds (rise over run along the centreline), dimensionless."""
        return self._spline(np.mod(s, self.length_m), 1)

    def scaled(self, factor: float) -> "ElevationProfile":
        z0 = self.z_m[0]
        return ElevationProfile(self.s_m.copy(), z0 + factor * (self.z_m - z0), self.length_m, self.name)


class Track:
    """A closed centreline with queries by distance and nearest-point projection."""

    def __init__(self, name: str, segments: list[Segment], origin: GeoOrigin, width_m: float,
                 start_finish_s_m: float = 0.0, elevation: ElevationProfile | None = None,
                 elevation_profiles: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
                 source: str = "", description: str = ""):
        self.name = name
        self.segments = segments
        self.origin = origin
        self.width_m = width_m
        self.start_finish_s_m = start_finish_s_m
        self.length_m = segments[-1].s0_m + segments[-1].length_m
        self.elevation = elevation
        self.elevation_profiles = dict(elevation_profiles or {})
        self.source = source
        self.description = description
        self._s0 = np.array([g.s0_m for g in segments])
        grid = np.arange(0.0, self.length_m, 0.5)
        x, y = self.position(grid)
        self._grid_s = grid
        self._tree = cKDTree(np.column_stack([x, y]))
        # fine table for the scalar projection used in the 1600 Hz rider loop
        n_fine = int(np.ceil(self.length_m / 0.25))
        fine = np.linspace(0.0, self.length_m, n_fine, endpoint=False)
        fx, fy = self.position(fine)
        fth = self.heading(fine)
        self._fine = (fine, fx.tolist(), fy.tolist(), np.cos(fth).tolist(), np.sin(fth).tolist(),
                      self.curvature(fine).tolist(), self.length_m / n_fine, n_fine)

    # -- elevation --------------------------------------------------------------
    def with_elevation(self, profile: str | None, scale: float = 1.0) -> "Track":
        """A copy with a named elevation profile of the track file (None: flat)."""
        if profile is None:
            elev = None
        else:
            if profile not in self.elevation_profiles:
                raise ValueError(f"track '{self.name}' ({self.source}): no elevation profile '{profile}' "
                                 f"(profiles: {', '.join(self.elevation_profiles) or 'none'})")
            s, z = self.elevation_profiles[profile]
            elev = ElevationProfile(s, z, self.length_m, profile).scaled(scale)
        return Track(self.name, self.segments, self.origin, self.width_m, self.start_finish_s_m, elev,
                     self.elevation_profiles, self.source, self.description)

    # -- queries by distance -----------------------------------------------------
    def wrap(self, s):
        return np.mod(s, self.length_m)

    def _locate(self, s):
        s = self.wrap(np.asarray(s, dtype=float))
        idx = np.clip(np.searchsorted(self._s0, s, side="right") - 1, 0, len(self.segments) - 1)
        return s, idx, s - self._s0[idx]

    def position(self, s):
        """(x_m, y_m) of the centreline at distance s (scalar or array)."""
        s, idx, sig = self._locate(s)
        x = np.empty_like(sig)
        y = np.empty_like(sig)
        for i in np.unique(idx):
            m = idx == i
            g = self.segments[i]
            dx, dy = g.displacement(sig[m])
            x[m] = g.x0_m + dx
            y[m] = g.y0_m + dy
        return (x, y) if np.ndim(s) else (float(x), float(y))

    def _per_segment(self, s, quantity: str):
        """A segment quantity ('heading', 'curvature') at lap distance(s) s, each point from its segment."""
        s, idx, sig = self._locate(s)
        out = np.empty_like(sig)
        for i in np.unique(idx):
            m = idx == i
            out[m] = getattr(self.segments[i], quantity)(sig[m])
        return out if np.ndim(s) else float(out)

    def heading(self, s):
        """Heading theta(s), rad, CCW from east, unwrapped within a lap."""
        return self._per_segment(s, "heading")

    def curvature(self, s):
        """Curvature kappa(s), 1/m, positive = left-hand bend."""
        return self._per_segment(s, "curvature")

    def elevation_m(self, s):
        if self.elevation is None:
            return np.zeros_like(np.asarray(s, dtype=float)) if np.ndim(s) else 0.0
        return self.elevation.z(s) if np.ndim(s) else float(self.elevation.z(s))

    def grade(self, s):
        """Road grade dz/ds along the direction of travel (positive = uphill)."""
        if self.elevation is None:
            return np.zeros_like(np.asarray(s, dtype=float)) if np.ndim(s) else 0.0
        return self.elevation.grade(s) if np.ndim(s) else float(self.elevation.grade(s))

    # -- projection ---------------------------------------------------------------
    def project(self, x_m, y_m, s_hint=None):
        """Nearest centreline point: returns (s_m, lateral_m), lateral positive to the left.

        Coarse search on a 0.5 m grid (k-d tree; or near ``s_hint`` when given), then Newton on
        f(s) = (c(s) - p) . t(s) = 0 with f'(s) = 1 + kappa (c(s) - p) . n(s).
        """
        x = np.atleast_1d(np.asarray(x_m, dtype=float))
        y = np.atleast_1d(np.asarray(y_m, dtype=float))
        if s_hint is None:
            _, j = self._tree.query(np.column_stack([x, y]))
            s = self._grid_s[j]
        else:
            s = np.atleast_1d(np.asarray(s_hint, dtype=float)).copy()
        for _ in range(6):
            cx, cy = self.position(s)
            th = self.heading(s)
            k = self.curvature(s)
            ex, ey = cx - x, cy - y
            tx, ty = np.cos(th), np.sin(th)
            nx, ny = -ty, tx
            f = ex * tx + ey * ty
            fp = 1.0 + k * (ex * nx + ey * ny)
            step = -f / np.where(np.abs(fp) > 0.1, fp, 0.1)
            s = self.wrap(s + np.clip(step, -5.0, 5.0))
        cx, cy = self.position(s)
        th = self.heading(s)
        lat = (x - cx) * -np.sin(th) + (y - cy) * np.cos(th)
        if np.ndim(x_m) == 0:
            return float(s[0]), float(lat[0])
        return s, lat

    def project_near(self, x_m: float, y_m: float, s_hint: float) -> tuple[float, float]:
        """Scalar fast projection near ``s_hint`` (within ~+-20 m): walk a 0.25 m table to the nearest
        node i, then the osculating-circle step d = e_t / (1 - kappa_i e_n) from it; returns
        (s, lateral). Error below 1e-4 m for points within the track width; pure Python, a few us."""
        S, X, Y, C, Sn, K, ds, n = self._fine
        i = int(round(s_hint / ds)) % n
        for _ in range(200):
            ex, ey = x_m - X[i], y_m - Y[i]
            k = int(round((ex * C[i] + ey * Sn[i]) / ds))
            if k == 0:
                break
            i = (i + max(-20, min(20, k))) % n
        ex, ey = x_m - X[i], y_m - Y[i]
        e_t = ex * C[i] + ey * Sn[i]
        e_n = -ex * Sn[i] + ey * C[i]
        d = e_t / (1.0 - K[i] * e_n)
        s = (i * ds + d) % self.length_m
        return s, e_n - 0.5 * K[i] * d * d

    def lateral_to_xy(self, s, lateral_m):
        """Point at distance s and lateral offset (left positive)."""
        x, y = self.position(s)
        th = self.heading(s)
        return x - np.sin(th) * lateral_m, y + np.cos(th) * lateral_m

    # -- GPS ----------------------------------------------------------------------
    def to_geodetic(self, x_m, y_m, z_m=0.0):
        """Local ENU -> (lat_deg, lon_deg, alt_m) about the track's GPS origin."""
        return self.origin.enu_to_geodetic(x_m, y_m, z_m)

    def from_geodetic(self, lat_deg, lon_deg, alt_m=None):
        return self.origin.geodetic_to_enu(lat_deg, lon_deg, alt_m)

    def lap_distance_crossings(self, s_unwrapped) -> np.ndarray:
        """Indices where an unwrapped distance trace crosses the start/finish line (lap starts)."""
        lap = np.floor((np.asarray(s_unwrapped) - self.start_finish_s_m) / self.length_m)
        return np.flatnonzero(np.diff(lap) > 0) + 1

    def summary(self) -> str:
        k = self.curvature(self._grid_s)
        kind = {g.kind for g in self.segments}
        elev = "flat" if self.elevation is None else (
            f"{self.elevation.name}: {np.ptp(self.elevation.z(self._grid_s)):.1f} m range")
        return (f"{self.name}: {self.length_m:.1f} m, {len(self.segments)} segments ({', '.join(sorted(kind))}), "
                f"min radius {1.0 / max(np.max(np.abs(k)), 1e-12):.1f} m, {elev}")


# ---------------------------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------------------------
def _turn_sign(node: ConfigNode, key: str = "turn") -> float:
    return {"left": 1.0, "right": -1.0}[node.string(key, choices=("left", "right"))]


def _segment_specs(node: ConfigNode):
    """Yield (kind, length or 'auto', k_end, label, node) with curvature at the end of each piece."""
    raw = node.raw("segments")
    if not isinstance(raw, list) or not raw:
        raise node.error("segments", "a non-empty list of segments", raw)
    k_prev = 0.0
    specs = []
    for i, item in enumerate(raw):
        seg = ConfigNode(item, node.file, f"segments[{i}]") if isinstance(item, dict) else None
        if seg is None:
            raise node.error(f"segments[{i}]", "a mapping with 'type'", item)
        kind = seg.string("type", choices=("straight", "arc", "clothoid"))
        label = seg.string("label", default=f"{kind} {i}")
        if kind == "straight":
            length = seg.raw("length_m")
            if length != "auto":
                length = seg.number("length_m", gt=0)
            specs.append(("straight", length, 0.0, 0.0, label, seg))
            k_prev = 0.0
        elif kind == "arc":
            r = seg.number("radius_m", gt=0)
            k = _turn_sign(seg) / r
            ang = np.radians(seg.number("angle_deg", gt=0, le=360))
            specs.append(("arc", ang * r, k, 0.0, label, seg))
            k_prev = k
        else:
            length = seg.number("length_m", gt=0)
            if "end_radius_m" in seg:
                k1 = _turn_sign(seg) / seg.number("end_radius_m", gt=0)
            else:
                k1 = 0.0
            specs.append(("clothoid", length, k_prev, (k1 - k_prev) / length, label, seg))
            k_prev = k1
    return specs


def _chain(specs, x0, y0, th0, lengths) -> list[Segment]:
    segs = []
    s, x, y, th = 0.0, x0, y0, th0
    for (kind, _, k0, c, label, _node), length in zip(specs, lengths):
        k0 = 0.0 if kind == "straight" else k0
        g = Segment(kind, float(length), float(k0), float(c), s, x, y, th, label)
        dx, dy = g.displacement(np.array([length]))
        x, y, th = x + float(dx[0]), y + float(dy[0]), float(g.heading(length))
        s += length
        segs.append(g)
    return segs


def _end_state(segs: list[Segment]):
    g = segs[-1]
    dx, dy = g.displacement(np.array([g.length_m]))
    return g.x0_m + float(dx[0]), g.y0_m + float(dy[0]), float(g.heading(g.length_m))


def _solve_auto(specs, x0, y0, th0, node: ConfigNode):
    auto = [i for i, sp in enumerate(specs) if sp[1] == "auto"]
    lengths = [0.0 if sp[1] == "auto" else sp[1] for sp in specs]
    if not auto:
        return lengths
    if len(auto) != 2:
        raise node.error("segments", "zero or two straights with length_m: auto "
                         "(two unknown lengths close the two position equations)",
                         f"{len(auto)} auto straights")
    base = _chain(specs, x0, y0, th0, lengths)
    xe, ye, _ = _end_state(base)
    # the end point is linear in the two straight lengths: p_end = p_base + L1 t1 + L2 t2
    t = np.array([[np.cos(base[i].theta0_rad), np.sin(base[i].theta0_rad)] for i in auto]).T
    if abs(np.linalg.det(t)) < 1e-3:
        raise node.error("segments", "two auto straights that are not parallel", "nearly parallel headings")
    sol = np.linalg.solve(t, np.array([x0 - xe, y0 - ye]))
    for i, L in zip(auto, sol):
        if L <= 0:
            raise ConfigError(node.file, f"segments[{i}].length_m",
                              "auto length > 0 (the other segments cannot close with a positive straight "
                              "here; adjust the angles or lengths)", float(L))
        lengths[i] = float(L)
    return lengths


def load_track(path: str | Path) -> Track:
    """Load ``configs/tracks/NAME.yaml`` (or a path). Raises ConfigError / TrackClosureError."""
    path = Path(path)
    if not path.exists() and not path.suffix:
        path = config_path("tracks", f"{path}.yaml")
    node = load_yaml(path)
    name = node.string("name")
    gps = node.child("gps_origin")
    origin = GeoOrigin(gps.number("lat_deg", ge=-90, le=90), gps.number("lon_deg", ge=-180, le=180),
                       gps.number("alt_m", default=0.0))
    start = node.child("start", default={})
    x0 = start.number("x_m", default=0.0)
    y0 = start.number("y_m", default=0.0)
    th0 = np.radians(start.number("heading_deg", default=0.0))
    width = node.number("width_m", gt=0)
    tol = node.child("closure_tolerance", default={})
    tol_pos = tol.number("position_m", default=DEFAULT_CLOSURE_POSITION_M, gt=0)
    tol_head = tol.number("heading_deg", default=DEFAULT_CLOSURE_HEADING_DEG, gt=0)

    specs = _segment_specs(node)
    lengths = _solve_auto(specs, x0, y0, th0, node)
    segs = _chain(specs, x0, y0, th0, lengths)
    xe, ye, the = _end_state(segs)
    gap = float(np.hypot(xe - x0, ye - y0))
    turn = the - th0
    head_err = np.degrees(abs(turn) - 2 * np.pi)
    if gap > tol_pos or abs(head_err) > tol_head:
        raise TrackClosureError(
            f"{path}: track '{name}' does not close: end point is ({xe:.3f}, {ye:.3f}) m, start "
            f"({x0:.3f}, {y0:.3f}) m, gap {gap:.3f} m (tolerance {tol_pos} m); total turning "
            f"{np.degrees(turn):.3f} deg, must be +-360 (error {head_err:.3f} deg, tolerance {tol_head} deg). "
            f"Adjust segment lengths/angles or mark two non-parallel straights 'length_m: auto'.")
    length = segs[-1].s0_m + segs[-1].length_m

    profiles: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    prof_node = node.child("elevation_profiles", default={})
    for pname in prof_node.keys():
        p = prof_node.child(pname)
        s = p.array("s_m", ndim=1, increasing=True)
        z = p.array("z_m", ndim=1, shape=(len(s),))
        if s[0] != 0.0 or s[-1] >= length:
            raise p.error("s_m", f"distances starting at 0 and below the lap length {length:.2f} m "
                          "(the profile is periodic: z at the lap length equals z at 0)",
                          f"[{s[0]}, ..., {s[-1]}]")
        profiles[pname] = (s, z)
    start_s = node.number("start_finish_s_m", default=0.0, ge=0.0)
    if start_s >= length:
        raise node.error("start_finish_s_m", f"a distance below the lap length {length:.2f} m", start_s)
    track = Track(name, segs, origin, width, start_s, None, profiles, str(path),
                  node.string("description", default=""))
    elev = node.raw("elevation", default="flat")
    if elev != "flat":
        if not isinstance(elev, str):
            raise node.error("elevation", "'flat' or the name of an elevation profile", elev)
        try:
            track = track.with_elevation(elev)
        except ValueError as exc:
            raise node.error("elevation", f"a profile name from elevation_profiles ({exc})", elev) from None
    return track


def available_tracks() -> list[str]:
    return sorted(p.stem for p in config_path("tracks").glob("*.yaml"))
