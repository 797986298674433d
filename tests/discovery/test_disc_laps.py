"""Lap detection on a synthetic circuit (GPS and distance) and splits by whole laps."""
import numpy as np
import pytest

from observer.discovery.laps import (detect_laps, detect_laps_distance, detect_laps_gps, lap_ids, latlon_to_local_m,
                                     split_laps)
from observer.discovery.logdata import LogError

from .synth import LAT0, LON0, R_REAR, make_lap_log


@pytest.fixture(scope="module")
def lap_log():
    return make_lap_log(4.6, seed=3, start_frac=0.37)


def test_gps_laps_match_the_true_crossings(lap_log):
    log, truth = lap_log
    laps = detect_laps_gps(log)
    complete = [lp for lp in laps if lp.complete]
    # the default line passes through the first fix: the first piece is a whole lap, the last is partial
    assert laps[0].complete and not laps[-1].complete
    assert len(complete) == 4
    ends = np.array([lp.t_end_s for lp in complete])
    # every boundary is late by the GPS latency (0.10 s in the synthetic logger), no more
    assert np.allclose(ends, truth["t_cross"][:4] + 0.10, atol=0.06)


def test_gps_laps_with_a_given_line_have_partial_first_and_last(lap_log):
    log, truth = lap_log
    # a line across the first straight (x = 0, y from -90 to -30 m in the synthetic circuit frame)
    to_deg = lambda n: LAT0 + np.degrees(n / 6378137.0)
    laps = detect_laps_gps(log, line_latlon=((to_deg(-90.0), LON0), (to_deg(-30.0), LON0)))
    assert not laps[0].complete and not laps[-1].complete
    durations = [lp.duration_s for lp in laps if lp.complete]
    assert len(durations) >= 3
    assert np.ptp(durations) < 0.05 * np.mean(durations)


def test_distance_laps_estimate_the_lap_length(lap_log):
    log, truth = lap_log
    laps = detect_laps_distance(log, R_REAR)
    complete = [lp for lp in laps if lp.complete]
    assert len(complete) == 4
    for lp in complete:
        assert lp.distance_m == pytest.approx(truth["lap_length_m"], rel=0.01)


def test_split_never_mixes_laps(lap_log):
    log, _ = lap_log
    laps = detect_laps(log, wheel_radius_m=R_REAR)
    for scheme in ("alternate", "first_k"):
        train, held = split_laps(laps, scheme=scheme)
        assert train and held
        assert not {lp.index for lp in train} & {lp.index for lp in held}
        ids = lap_ids(laps, log.n)
        tr = np.isin(ids, [lp.index for lp in train])
        he = np.isin(ids, [lp.index for lp in held])
        assert not np.any(tr & he)
        for lp in train + held:          # each lap wholly in one set
            seg = ids[lp.i_start:lp.i_end]
            assert np.all(seg == lp.index)


def test_split_needs_two_laps():
    log, _ = make_lap_log(1.3, seed=0)
    with pytest.raises(LogError):
        split_laps(detect_laps_gps(log))


def test_local_projection_scale():
    e, n = latlon_to_local_m(LAT0 + 0.001, LON0 + 0.001, LAT0, LON0)
    assert n == pytest.approx(111.32, rel=0.01)
    assert e == pytest.approx(111.32 * np.cos(np.radians(LAT0)), rel=0.01)
