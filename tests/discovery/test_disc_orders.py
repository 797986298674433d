"""Computed order tracking on a swept-rpm signal with a planted half-order line and a fixed tone."""
import numpy as np
import pytest

from observer.discovery.orders import (apparent_order, crank_angle_rad, detect_order_lines, fold_frequency,
                                       max_valid_order, max_valid_rpm, order_collisions, order_map,
                                       order_spectrum, rpm_notch, track_order)

FS = 800.0


def swept(seed=0, seconds=40.0, tone_hz=150.0, a05=2.0, a1=0.0, noise=0.5):
    rng = np.random.default_rng(seed)
    t = np.arange(0, seconds, 1 / FS)
    rpm = 4000 + 10000 * (0.5 - 0.5 * np.cos(2 * np.pi * t / seconds))   # 4,000 -> 14,000 -> 4,000
    th = crank_angle_rad(t, rpm)
    gain = (rpm / 10000.0) ** 2
    x = a05 * gain * np.cos(0.5 * th + 0.4) + a1 * gain * np.cos(th) + noise * rng.standard_normal(len(t))
    x += 1.5 * np.sin(2 * np.pi * tone_hz * t)                              # fixed-frequency tone
    return t, rpm, x


def test_half_order_line_found_and_its_amplitude_follows_rpm():
    t, rpm, x = swept()
    lines = {ln.order: ln for ln in detect_order_lines(x, t, rpm, orders=(0.5, 1.0, 1.5, 2.0))}
    half = lines[0.5]
    assert half.is_order
    assert half.coverage > 0.9
    assert half.rpm_exponent == pytest.approx(2.0, abs=0.15)          # planted (rpm/10000)^2
    assert half.amplitude_ref == pytest.approx(2.0, rel=0.1)           # 2.0 at 10,000 rpm
    assert half.rpm_corr > 0.95


def test_fixed_tone_is_not_reported_as_an_order():
    t, rpm, x = swept(a05=0.0)
    # the 150 Hz tone passes order 1 at 9,000 rpm, 1.5 at 6,000 and 2 at 4,500: none is an order line
    for ln in detect_order_lines(x, t, rpm, orders=(0.5, 1.0, 1.5, 2.0)):
        assert not ln.is_order, ln


def test_order_spectrum_peaks_at_the_planted_orders():
    t, rpm, x = swept(a05=1.0, a1=1.0, noise=0.1)
    orders, amp = order_spectrum(x, t, rpm, samples_per_rev=4)
    top = orders[np.argsort(amp)[-2:]]
    assert set(np.round(top, 2)) == {0.5, 1.0}


def test_aliasing_rules():
    assert max_valid_order(15000, FS) == pytest.approx(1.6)
    assert max_valid_rpm(2.0, FS) == pytest.approx(12000.0)
    assert fold_frequency(500.0, FS) == pytest.approx(300.0)
    assert fold_frequency(900.0, FS) == pytest.approx(100.0)
    assert apparent_order(2.5, 12000, FS) == pytest.approx(1.5)
    assert 3.0 in order_collisions(1.0, 12000, FS, [1.5, 2.0, 3.0], 0.02)
    assert 3.5 in order_collisions(0.5, 12000, FS, [1.5, 2.0, 3.5], 0.02)


def test_aliased_order_is_flagged_and_tracked_at_its_folded_frequency():
    t, rpm, _ = swept(a05=0.0)
    th = crank_angle_rad(t, rpm)
    x = np.cos(2.5 * th) + 0.1 * np.random.default_rng(1).standard_normal(len(t))
    tr = track_order(x, t, rpm, 2.5, fs_hz=FS)
    assert tr.aliased.any() and (~tr.aliased).any()
    assert np.median(tr.snr) > 5      # sampled values are exact, so demodulation still sees it


def test_order_map_marks_invalid_cells():
    t, rpm, x = swept()
    om = order_map(x, t, rpm, orders=np.array([0.5, 1.0, 2.0, 3.0]), rpm_edges=np.arange(4000, 14001, 2000))
    j = list(om.orders).index(0.5)
    assert np.nanargmax(om.amplitude[:, j]) == len(om.rpm_centres) - 1   # grows with rpm
    assert not om.valid[-1, 3] and om.valid[0, 0]                       # order 3 at 13,000 rpm aliases


def test_rpm_notch_removes_the_line_and_keeps_slow_dynamics():
    t, rpm, _ = swept(a05=0.0)
    th = crank_angle_rad(t, rpm)
    slow = np.sin(2 * np.pi * 2.0 * t)
    line = 2.0 * np.cos(0.5 * th) + 1.0 * np.cos(th)
    y = rpm_notch(slow + line, t, rpm, orders=(0.5, 1.0))
    core = slice(4000, -4000)
    resid = y[core] - slow[core]
    assert np.sqrt(np.mean(resid ** 2)) < 0.1 * np.sqrt(np.mean(line[core] ** 2))
