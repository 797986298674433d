"""Lap detection and the training / held-out split by whole laps.

Two detectors:

* GPS (:func:`detect_laps_gps`): the held 10 Hz fixes (``gps_lat_deg``, ``gps_lon_deg``, held at 800 Hz)
  are reduced to their update instants, projected to a local east/north plane (equirectangular about
  the first fix, adequate over a circuit's few km), and the start/finish line is a segment of finite
  half-width, by default through the first moving fix and perpendicular to the direction of travel
  there (or a given pair of lat/lon end points). A lap boundary is a crossing of that segment in the
  direction of travel, interpolated in time between the two fixes; crossings closer than
  ``min_lap_s`` to the previous one are ignored (GPS jitter at the line). The GPS latency (6.6.12)
  shifts every boundary by the same delay, which does not matter for splitting.

* Distance (:func:`detect_laps_distance`): road distance from the integrated rear (or front) wheel speed
  times a nominal rolling radius; boundaries every ``lap_length_m`` from a start offset. With no lap
  length given it is estimated as the distance lag of the strongest repeat of the yaw rate
  (autocorrelation of wz on a 1 m distance grid): a circuit repeats its corners every lap.

Pieces before the first and after the last boundary are partial (``complete=False``) unless they span
the whole circuit (the default GPS line passes through the first fix, so the first piece can be a
full lap). Laps whose duration is far from the median complete lap are marked partial too (pit
stops, red flags). Splits (:func:`split_laps`) use complete laps only and never mix samples of a lap.

Lap position (:func:`lap_fraction`) is distance since the lap's start divided by that lap's distance,
so that averages against lap position line up across laps even with a mis-scaled wheel radius.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from observer.discovery.logdata import LogData, LogError

#: WGS84 equatorial radius, m (NIMA TR8350.2); local flat projection over a circuit.
EARTH_RADIUS_M = 6378137.0


@dataclass(frozen=True)
class Lap:
    """One lap: samples ``i_start <= i < i_end`` of the log, times ``t_start_s .. t_end_s``."""

    index: int
    i_start: int
    i_end: int
    t_start_s: float
    t_end_s: float
    complete: bool
    distance_m: float = float("nan")

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s

    def mask(self, n: int) -> np.ndarray:
        m = np.zeros(n, dtype=bool)
        m[self.i_start:self.i_end] = True
        return m


def latlon_to_local_m(lat_deg, lon_deg, lat0_deg: float, lon0_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """East and north offsets, m, from (lat0, lon0); equirectangular projection."""
    lat = np.radians(np.asarray(lat_deg, float))
    lon = np.radians(np.asarray(lon_deg, float))
    la0, lo0 = np.radians(lat0_deg), np.radians(lon0_deg)
    east = EARTH_RADIUS_M * np.cos(la0) * (lon - lo0)
    north = EARTH_RADIUS_M * (lat - la0)
    return east, north


def gps_fix_indices(lat_deg: np.ndarray, lon_deg: np.ndarray) -> np.ndarray:
    """Indices of the 800 Hz samples where a new GPS fix arrives (held value changes), incl. sample 0."""
    lat = np.asarray(lat_deg, float)
    lon = np.asarray(lon_deg, float)
    change = np.ones(len(lat), dtype=bool)
    change[1:] = (np.diff(lat) != 0) | (np.diff(lon) != 0)
    return np.flatnonzero(change)


def _segment_crossings(px, py, ax, ay, bx, by):
    """For the polyline p and segment a-b: (k, s) for every polyline step k -> k+1 that crosses a-b,
    s in [0,1) the fraction along that step, plus the sign of the crossing (cross product)."""
    dx, dy = np.diff(px), np.diff(py)
    ex, ey = bx - ax, by - ay
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        s = ((ax - px[:-1]) * ey - (ay - py[:-1]) * ex) / denom   # along the polyline step
        u = ((ax - px[:-1]) * dy - (ay - py[:-1]) * dx) / denom   # along the line segment
    ok = (denom != 0) & (s >= 0) & (s < 1) & (u >= 0) & (u <= 1)
    k = np.flatnonzero(ok)
    return k, s[k], np.sign(denom[k])


def detect_laps_gps(log: LogData, *, line_latlon: tuple[tuple[float, float], tuple[float, float]] | None = None,
                    line_half_width_m: float = 25.0, min_lap_s: float = 15.0,
                    min_speed_mps: float = 3.0, duration_tolerance: float = 0.25) -> list[Lap]:
    """Laps from start/finish crossings of the GPS track (see module docstring).

    line_latlon: ((lat_a, lon_a), (lat_b, lon_b)) end points of the line; default: through the first
    fix that moves faster than ``min_speed_mps``, perpendicular to the travel there, ``line_half_width_m``
    each side.
    """
    for c in ("gps_lat_deg", "gps_lon_deg"):
        if c not in log.columns:
            raise LogError(f"{log.source}: GPS lap detection needs column {c!r}")
    t = log.t_s
    idx = gps_fix_indices(log["gps_lat_deg"], log["gps_lon_deg"])
    if len(idx) < 4:
        raise LogError(f"{log.source}: only {len(idx)} distinct GPS fixes; cannot detect laps")
    lat, lon, tf = log["gps_lat_deg"][idx], log["gps_lon_deg"][idx], t[idx]
    x, y = latlon_to_local_m(lat, lon, lat[0], lon[0])
    default_line = line_latlon is None
    if default_line:
        step = np.hypot(np.diff(x), np.diff(y))
        speed = step / np.maximum(np.diff(tf), 1e-9)
        moving = np.flatnonzero(speed > min_speed_mps)
        if len(moving) == 0:
            raise LogError(f"{log.source}: GPS never moves faster than {min_speed_mps} m/s; no laps")
        k0 = int(moving[0])
        hx, hy = (x[k0 + 1] - x[k0]) / step[k0], (y[k0 + 1] - y[k0]) / step[k0]
        # the line through fix k0 (nudged back 1 % of a step so the first piece starts on it), normal = heading
        cx, cy = x[k0] - 0.01 * step[k0] * hx, y[k0] - 0.01 * step[k0] * hy
        ax_, ay_ = cx - line_half_width_m * hy, cy + line_half_width_m * hx
        bx_, by_ = cx + line_half_width_m * hy, cy - line_half_width_m * hx
    else:
        (la_a, lo_a), (la_b, lo_b) = line_latlon
        ax_, ay_ = latlon_to_local_m(la_a, lo_a, lat[0], lon[0])
        bx_, by_ = latlon_to_local_m(la_b, lo_b, lat[0], lon[0])
        ax_, ay_, bx_, by_ = float(ax_), float(ay_), float(bx_), float(by_)
    k, s, sign = _segment_crossings(x, y, ax_, ay_, bx_, by_)
    if len(k) == 0:
        t_cross = np.array([])
    else:
        # direction of travel: the sign of the majority of crossings (the circuit's sense)
        forward = sign == (1.0 if np.sum(sign > 0) >= np.sum(sign < 0) else -1.0)
        k, s = k[forward], s[forward]
        t_cross = tf[k] + s * (tf[k + 1] - tf[k])
    kept: list[float] = []
    for tc in t_cross:
        if not kept or tc - kept[-1] >= min_lap_s:
            kept.append(float(tc))
    first_on_line = default_line
    return _laps_from_boundaries(log, np.asarray(kept), first_piece_on_line=first_on_line,
                                 duration_tolerance=duration_tolerance)


def wheel_distance_m(log: LogData, wheel_radius_m: float, wheel: str = "rear") -> np.ndarray:
    """Cumulative road distance, m, from the wheel's angular speed (trapezoidal integration)."""
    w = log[f"wheel_{wheel}_radps"]
    v = w * wheel_radius_m
    s = np.zeros(log.n)
    s[1:] = np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(log.t_s))
    return s


def estimate_lap_length_m(s_m: np.ndarray, signal: np.ndarray, *, min_lap_m: float = 500.0,
                          grid_m: float = 1.0) -> float:
    """Distance lag of the strongest repeat of ``signal`` (e.g. yaw rate) against road distance.

    The signal is resampled on a uniform distance grid and autocorrelated (FFT); the lap length is
    the lag of the highest autocorrelation peak beyond ``min_lap_m``, refined by a parabola.
    """
    grid = np.arange(s_m[0], s_m[-1], grid_m)
    if len(grid) < 2.2 * min_lap_m / grid_m:
        raise LogError("log covers less than two laps' distance; give lap_length_m")
    _, first = np.unique(s_m, return_index=True)
    z = np.interp(grid, s_m[first], signal[first])
    z = z - z.mean()
    n = len(z)
    f = np.fft.rfft(z, 2 * n)
    ac = np.fft.irfft(f * np.conj(f))[:n]
    ac = ac / ac[0] / (1.0 - np.arange(n) / n)  # unbiased: longer lags are not penalised
    lo = int(min_lap_m / grid_m)
    hi = int(0.6 * n)  # need at least ~40 % overlap for a trustworthy lag
    if hi <= lo + 2:
        raise LogError("log too short to estimate the lap length; give lap_length_m")
    seg = ac[lo:hi]
    peaks = np.flatnonzero((seg[1:-1] > seg[:-2]) & (seg[1:-1] >= seg[2:])) + 1
    if len(peaks) == 0:
        raise LogError("no repeat of the yaw rate with distance; give lap_length_m")
    # the first strong repeat, not a multiple of it (two laps repeat as well as one)
    best = seg[peaks].max()
    k = lo + int(peaks[np.argmax(seg[peaks] >= 0.9 * best)])
    if 0 < k < n - 1:
        a, b, c = ac[k - 1], ac[k], ac[k + 1]
        den = a - 2 * b + c
        k = k + (0.5 * (a - c) / den if den != 0 else 0.0)
    return float(k * grid_m)


def detect_laps_distance(log: LogData, wheel_radius_m: float, *, lap_length_m: float | None = None,
                         start_offset_m: float = 0.0, wheel: str = "rear",
                         duration_tolerance: float = 0.25) -> list[Lap]:
    """Laps from integrated wheel-speed distance (see module docstring)."""
    s = wheel_distance_m(log, wheel_radius_m, wheel)
    if lap_length_m is None:
        if "wz_radps" not in log.columns:
            raise LogError(f"{log.source}: no lap length given and no wz_radps to estimate it")
        lap_length_m = estimate_lap_length_m(s, log["wz_radps"])
    nb = int(np.floor((s[-1] - start_offset_m) / lap_length_m))
    targets = start_offset_m + lap_length_m * np.arange(0 if start_offset_m > 0 else 1, nb + 1)
    targets = targets[(targets > s[0]) & (targets < s[-1])]
    t_b = np.interp(targets, s, log.t_s)
    return _laps_from_boundaries(log, t_b, first_piece_on_line=start_offset_m == 0.0,
                                 duration_tolerance=duration_tolerance, distance=s)


def _laps_from_boundaries(log: LogData, t_b: np.ndarray, *, first_piece_on_line: bool,
                          duration_tolerance: float, distance: np.ndarray | None = None) -> list[Lap]:
    t = log.t_s
    edges_t = np.concatenate([[t[0]], t_b, [t[-1] + 0.5 / log.fs_hz]])
    edges_i = np.searchsorted(t, edges_t, side="left")
    edges_i[-1] = log.n
    laps: list[Lap] = []
    n_pieces = len(edges_t) - 1
    for j in range(n_pieces):
        i0, i1 = int(edges_i[j]), int(edges_i[j + 1])
        if i1 - i0 < 2:
            continue
        bounded = (j > 0 or first_piece_on_line) and j < n_pieces - 1
        dist = float(distance[i1 - 1] - distance[i0]) if distance is not None else float("nan")
        laps.append(Lap(j, i0, i1, float(edges_t[j]), float(min(edges_t[j + 1], t[-1])), bounded, dist))
    complete = [lp for lp in laps if lp.complete]
    if complete:
        med = float(np.median([lp.duration_s for lp in complete]))
        laps = [lp if not lp.complete or abs(lp.duration_s - med) <= duration_tolerance * med
                else Lap(lp.index, lp.i_start, lp.i_end, lp.t_start_s, lp.t_end_s, False, lp.distance_m)
                for lp in laps]
    return [Lap(k, lp.i_start, lp.i_end, lp.t_start_s, lp.t_end_s, lp.complete, lp.distance_m)
            for k, lp in enumerate(laps)]


def detect_laps(log: LogData, *, wheel_radius_m: float | None = None, **kw) -> list[Lap]:
    """GPS laps when the log has moving GPS, otherwise distance laps (needs wheel_radius_m)."""
    if log.has("gps_lat_deg", "gps_lon_deg") and len(gps_fix_indices(log["gps_lat_deg"], log["gps_lon_deg"])) >= 4:
        try:
            laps = detect_laps_gps(log, **{k: v for k, v in kw.items() if k in
                                           ("line_latlon", "line_half_width_m", "min_lap_s", "min_speed_mps")})
            if sum(lp.complete for lp in laps) >= 1:
                return laps
        except LogError:
            pass
    if wheel_radius_m is None:
        raise LogError(f"{log.source}: no usable GPS laps and no wheel radius for distance laps")
    return detect_laps_distance(log, wheel_radius_m, **{k: v for k, v in kw.items()
                                                        if k in ("lap_length_m", "start_offset_m", "wheel")})


def lap_ids(laps: list[Lap], n: int, *, complete_only: bool = True) -> np.ndarray:
    """Per-sample lap index (-1 outside any kept lap)."""
    ids = np.full(n, -1, dtype=int)
    for lp in laps:
        if lp.complete or not complete_only:
            ids[lp.i_start:lp.i_end] = lp.index
    return ids


def lap_fraction(laps: list[Lap], s_m: np.ndarray) -> np.ndarray:
    """Position within each lap, 0..1, from cumulative distance (NaN outside complete laps)."""
    frac = np.full(len(s_m), np.nan)
    for lp in laps:
        if not lp.complete:
            continue
        seg = s_m[lp.i_start:lp.i_end]
        span = seg[-1] - seg[0]
        if span > 0:
            frac[lp.i_start:lp.i_end] = (seg - seg[0]) / span
    return frac


def split_laps(laps: list[Lap], *, scheme: str = "alternate", k: int | None = None) -> tuple[list[Lap], list[Lap]]:
    """(training, held-out) complete laps, never splitting a lap.

    scheme "alternate": even-numbered complete laps train, odd ones are held out (drift and tyre
    warm-up fall in both sets); "first_k": the first k complete laps train, the rest are held out
    (the honest forecast test). At least one lap in each set is required.
    """
    complete = [lp for lp in laps if lp.complete]
    if len(complete) < 2:
        raise LogError(f"need at least 2 complete laps to split, have {len(complete)}")
    if scheme == "alternate":
        train, held = complete[0::2], complete[1::2]
    elif scheme == "first_k":
        kk = len(complete) // 2 if k is None else int(k)
        if not 1 <= kk < len(complete):
            raise LogError(f"first_k split with k={kk} of {len(complete)} complete laps leaves a set empty")
        train, held = complete[:kk], complete[kk:]
    else:
        raise ValueError(f"unknown split scheme {scheme!r} (alternate, first_k)")
    return train, held


def laps_mask(laps: list[Lap], n: int) -> np.ndarray:
    m = np.zeros(n, dtype=bool)
    for lp in laps:
        m[lp.i_start:lp.i_end] = True
    return m
