"""Computed order tracking: engine-order content of a channel against rpm, with aliasing stated.

Crank angle from the logged rpm (12-tooth crank sensor, 6.6.1):
    theta(t) = 2 pi int_0^t rpm(t')/60 dt'                         (trapezoidal)
An engine order o is a component locked to crank angle, x_o(t) = A_o(t) cos(o theta(t) + phi_o), at
frequency f = o rpm / 60. The thesis (4.6, Fig. 4.18) found order 0.5 stronger than order 1 in the Y
accelerometer at 12,670 rpm (211.2 Hz) and removed both with rpm-tracking notches.

Aliasing at the logger's fs = 800 Hz (Nyquist 400 Hz). An order o is sampled without aliasing while
    o rpm / 60 < fs / 2,  i.e.  rpm < rpm_max(o) = 30 fs / o             (:func:`max_valid_order`)
so at fs = 800 Hz: orders 0.5 and 1 are valid to 48,000 and 24,000 rpm (always, on a 16,000 rpm engine);
order 1.5 to 16,000; order 2 to 12,000; order 3 to 8,000; order 4 to 6,000 rpm. Above that limit the
component appears at the folded frequency fold(f) = |((f + fs/2) mod fs) - fs/2| (:func:`fold_frequency`),
i.e. at the apparent order fold(o rpm/60) 60/rpm, which moves with rpm instead of staying put. The IMU's
1600 Hz sampling averaged to 800 Hz is a 2-tap mean, |H(f)| = |cos(pi f / 1600)|: a weak anti-alias
filter (-14 dB at 700 Hz), so folded high orders are attenuated, not removed. Two orders o, o' are
indistinguishable at the rpm where (o' -+ o) rpm/60 = m fs (:func:`order_collisions`): e.g. at
12,000 rpm order 3 lands on order 1 and order 3.5 on order 0.5.

Two estimators:
* :func:`resample_to_angle` / :func:`order_spectrum`: classic COT. The channel is first upsampled
  (polyphase, band-limited: valid because orders below the limit above are below Nyquist) and then
  interpolated onto a uniform crank-angle grid; an FFT over whole revolutions gives the order spectrum.
* :func:`track_order`: demodulation at the sample instants over windows of a fixed number of
  revolutions (Hann in crank angle), A_o = 2 |sum w x e^{-i o theta}| / sum w. It needs no
  interpolation; above the aliasing limit it measures the folded content, and it flags those windows.
  A noise floor is the median amplitude at off-orders o +- (0.06 .. 0.21), so the SNR says whether the
  line stands out of its neighbourhood in that window.

Order line versus fixed tone (:func:`detect_order_lines`): a real order stands out of its floor in
most windows across the rpm range; a fixed-frequency tone f0 (a resonance, a pump) passes a given order
only at the rpm 60 f0 / o, so it covers a narrow rpm band. The coverage (share of windows with SNR above
threshold) and the rpm span covered separate the two; the amplitude-rpm law is a log-log fit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

OFF_ORDERS: tuple[float, ...] = (-0.21, -0.17, -0.13, -0.09, -0.06, 0.06, 0.09, 0.13, 0.17, 0.21)


def crank_angle_rad(t_s: np.ndarray, rpm: np.ndarray) -> np.ndarray:
    """theta(t) = 2 pi int rpm/60 dt, trapezoidal, theta(t_0) = 0."""
    w = 2.0 * np.pi * np.asarray(rpm, float) / 60.0
    th = np.zeros(len(w))
    th[1:] = np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t_s))
    return th


def max_valid_order(rpm, fs_hz: float):
    """Highest order sampled without aliasing at this rpm: fs 60 / (2 rpm)."""
    return fs_hz * 60.0 / (2.0 * np.maximum(np.asarray(rpm, float), 1e-9))


def max_valid_rpm(order: float, fs_hz: float) -> float:
    """rpm above which ``order`` aliases: 30 fs / order."""
    return 30.0 * fs_hz / order


def fold_frequency(f_hz, fs_hz: float):
    """Apparent frequency in [0, fs/2] of a component at f_hz sampled at fs_hz."""
    f = np.asarray(f_hz, float)
    return np.abs(np.mod(f + fs_hz / 2.0, fs_hz) - fs_hz / 2.0)


def apparent_order(order: float, rpm, fs_hz: float):
    """Order at which ``order`` appears after sampling: fold(o rpm/60) 60/rpm."""
    rpm = np.asarray(rpm, float)
    return fold_frequency(order * rpm / 60.0, fs_hz) * 60.0 / np.maximum(rpm, 1e-9)


def order_collisions(order: float, rpm: float, fs_hz: float, candidates, resolution_orders: float) -> list[float]:
    """Candidate orders whose folded frequency lies within resolution of ``order``'s at this rpm."""
    f0 = fold_frequency(order * rpm / 60.0, fs_hz)
    tol_hz = resolution_orders * rpm / 60.0
    return [float(c) for c in candidates if c != order
            and abs(float(fold_frequency(c * rpm / 60.0, fs_hz)) - float(f0)) < tol_hz]


def validity_table(orders, fs_hz: float) -> list[dict]:
    """For the report: each order with the rpm above which it aliases."""
    return [{"order": float(o), "valid_below_rpm": max_valid_rpm(o, fs_hz)} for o in orders]


# ----------------------------------------------------------------------------- COT by resampling
def resample_to_angle(x: np.ndarray, t_s: np.ndarray, rpm: np.ndarray, samples_per_rev: int = 8,
                      upsample: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """x on a uniform crank-angle grid (samples_per_rev per revolution), band-limited interpolation
    (polyphase upsampling then linear interpolation on the fine grid)."""
    from scipy.signal import resample_poly
    th = crank_angle_rad(t_s, rpm)
    xf = resample_poly(np.asarray(x, float) - np.mean(x), upsample, 1)
    tf = np.linspace(t_s[0], t_s[0] + (len(t_s)) * (t_s[1] - t_s[0]), len(xf), endpoint=False)
    thf = np.interp(tf, t_s, th)
    grid = np.arange(0.0, th[-1], 2 * np.pi / samples_per_rev)
    return grid, np.interp(grid, thf, xf)


def order_spectrum(x: np.ndarray, t_s: np.ndarray, rpm: np.ndarray, *, samples_per_rev: int = 8,
                   revs_per_block: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Averaged amplitude order spectrum (Hann blocks of revs_per_block revolutions, 50 % overlap).

    Orders above max_valid_order(max rpm) are not trustworthy (see module docstring); the caller masks
    them using :func:`max_valid_order`.
    """
    _, xa = resample_to_angle(x, t_s, rpm, samples_per_rev)
    nb = samples_per_rev * revs_per_block
    if len(xa) < nb:
        raise ValueError("order_spectrum: record shorter than one block")
    w = np.hanning(nb)
    acc = np.zeros(nb // 2 + 1)
    k = 0
    for s in range(0, len(xa) - nb + 1, nb // 2):
        seg = xa[s:s + nb]
        acc += np.abs(np.fft.rfft((seg - seg.mean()) * w)) * 2.0 / w.sum()
        k += 1
    orders = np.fft.rfftfreq(nb, d=1.0 / samples_per_rev)
    return orders, acc / k


# ----------------------------------------------------------------------------- windowed demodulation
@dataclass
class OrderTrack:
    order: float
    t_s: np.ndarray          # window centre times
    rpm: np.ndarray          # window mean rpm
    amplitude: np.ndarray    # amplitude of the order in each window (signal units)
    floor: np.ndarray        # median amplitude at the off-orders
    phasor: np.ndarray       # complex amplitude (phase relative to theta = 0 at log start)
    aliased: np.ndarray      # True where o rpm/60 >= fs/2 (the window measured folded content)

    @property
    def snr(self) -> np.ndarray:
        return self.amplitude / np.maximum(self.floor, 1e-300)


class Demodulator:
    """Windowed demodulation on one log's crank angle: windows of ``revs`` revolutions (contiguous in
    time because theta is non-decreasing), Hann in crank angle. Phasors exp(-i o theta) are cached per
    order so that many channels share them."""

    def __init__(self, t_s: np.ndarray, rpm: np.ndarray, revs: float = 64, theta: np.ndarray | None = None):
        self.t_s = np.asarray(t_s, float)
        self.rpm = np.asarray(rpm, float)
        self.theta = crank_angle_rad(self.t_s, self.rpm) if theta is None else theta
        span = 2 * np.pi * revs
        wid = np.floor(self.theta / span).astype(np.int64)
        self.w = 0.5 * (1.0 - np.cos(2 * np.pi * (self.theta - wid * span) / span))
        # window starts (first sample of each distinct window id)
        self.starts = np.flatnonzero(np.r_[True, np.diff(wid) != 0])
        self.count = np.diff(np.r_[self.starts, len(wid)])
        self.wsum = np.add.reduceat(self.w, self.starts)
        self.rpm_w = np.add.reduceat(self.rpm, self.starts) / self.count
        self.t_w = np.add.reduceat(self.t_s, self.starts) / self.count
        self._ph: dict[float, np.ndarray] = {}

    def phasor(self, order: float) -> np.ndarray:
        p = self._ph.get(order)
        if p is None:
            if len(self._ph) >= 24:   # bounded memory: callers loop orders outside channels
                self._ph.clear()
            p = self._ph[order] = (np.exp(-1j * order * self.theta) * self.w).astype(np.complex64)
        return p

    def detrended(self, x: np.ndarray) -> np.ndarray:
        """x minus its weighted mean in each window (the DC would leak into low orders)."""
        x = np.asarray(x, float)
        mean = np.add.reduceat(self.w * x, self.starts) / np.maximum(self.wsum, 1e-300)
        return x - np.repeat(mean, self.count)

    def complex_amplitude(self, xd: np.ndarray, order: float) -> np.ndarray:
        return 2.0 * np.add.reduceat(xd * self.phasor(order), self.starts) / np.maximum(self.wsum, 1e-300)


def track_order(x: np.ndarray, t_s: np.ndarray, rpm: np.ndarray, order: float, *, revs_per_window: float = 64,
                min_rpm: float = 1500.0, fs_hz: float | None = None, theta: np.ndarray | None = None,
                demod: Demodulator | None = None) -> OrderTrack:
    """Amplitude of one order per window of revs_per_window revolutions (module docstring)."""
    fs = fs_hz or float(1.0 / np.median(np.diff(t_s)))
    dm = demod or Demodulator(t_s, rpm, revs_per_window, theta)
    xd = dm.detrended(x)
    z = dm.complex_amplitude(xd, order)
    offs = np.array([np.abs(dm.complex_amplitude(xd, order + d)) for d in OFF_ORDERS if order + d > 0])
    floor = np.median(offs, axis=0)
    # whole windows with the engine running (the last, partial window is dropped)
    keep = np.ones(len(z), dtype=bool)
    keep[-1] = False
    keep &= (dm.rpm_w >= min_rpm) & (dm.count > 8)
    alias = order * dm.rpm_w / 60.0 >= fs / 2.0
    return OrderTrack(order, dm.t_w[keep], dm.rpm_w[keep], np.abs(z)[keep], floor[keep], z[keep], alias[keep])


@dataclass
class OrderLine:
    order: float
    coverage: float              # share of windows with SNR above threshold
    rpm_span_covered: float      # (rpm range of detected windows) / (rpm range of all windows)
    median_snr: float
    amplitude_ref: float         # fitted amplitude at rpm_ref
    rpm_ref: float
    rpm_exponent: float          # A ~ rpm^exponent (log-log fit over detected windows)
    rpm_corr: float              # Pearson corr(log A, log rpm) over detected windows
    aliased_fraction: float      # share of windows above the aliasing limit
    is_order: bool               # passes the coverage and span tests (module docstring)

    def as_dict(self) -> dict:
        return {k: (float(v) if not isinstance(v, bool) else v) for k, v in self.__dict__.items()}


def detect_order_lines(x: np.ndarray, t_s: np.ndarray, rpm: np.ndarray, *, orders=(0.5, 1.0, 1.5, 2.0),
                       revs_per_window: float = 64, snr_threshold: float = 3.0, min_coverage: float = 0.5,
                       min_span: float = 0.5, rpm_ref: float = 10000.0, min_rpm: float = 1500.0,
                       fs_hz: float | None = None) -> list[OrderLine]:
    """Order lines of x against rpm (module docstring): one OrderLine per candidate order."""
    dm = Demodulator(t_s, rpm, revs_per_window)
    out = []
    for o in orders:
        tr = track_order(x, t_s, rpm, o, min_rpm=min_rpm, fs_hz=fs_hz, demod=dm)
        if len(tr.amplitude) < 4:
            out.append(OrderLine(o, 0.0, 0.0, 0.0, 0.0, rpm_ref, 0.0, 0.0, 0.0, False))
            continue
        det = tr.snr > snr_threshold
        cov = float(det.mean())
        span_all = float(np.ptp(tr.rpm))
        span = float(np.ptp(tr.rpm[det]) / span_all) if det.sum() >= 2 and span_all > 0 else (1.0 if det.all() else 0.0)
        expo, corr, a_ref = 0.0, 0.0, 0.0
        if det.sum() >= 3:
            lr, la = np.log(tr.rpm[det]), np.log(np.maximum(tr.amplitude[det], 1e-300))
            if np.ptp(lr) > 1e-6:
                expo, c0 = np.polyfit(lr, la, 1)
                corr = float(np.corrcoef(lr, la)[0, 1])
                a_ref = float(np.exp(c0 + expo * np.log(rpm_ref)))
            else:
                a_ref = float(np.exp(la.mean()))
        out.append(OrderLine(o, cov, span, float(np.median(tr.snr)), a_ref, rpm_ref, float(expo), corr,
                             float(tr.aliased.mean()), cov >= min_coverage and span >= min_span))
    return out


# ----------------------------------------------------------------------------- order map
@dataclass
class OrderMap:
    orders: np.ndarray
    rpm_centres: np.ndarray
    amplitude: np.ndarray     # rpm bins x orders, mean amplitude (NaN where no window)
    valid: np.ndarray         # rpm bins x orders: False where the order aliases at that rpm


def order_map(x: np.ndarray, t_s: np.ndarray, rpm: np.ndarray, *, orders=None, rpm_edges=None,
              revs_per_window: float = 64, fs_hz: float | None = None) -> OrderMap:
    """Amplitude on an (rpm, order) grid by windowed demodulation; the aliased cells are flagged."""
    fs = fs_hz or float(1.0 / np.median(np.diff(t_s)))
    orders = np.arange(0.25, 4.01, 0.05) if orders is None else np.asarray(orders, float)
    rpm_edges = np.arange(2000, 16001, 1000) if rpm_edges is None else np.asarray(rpm_edges, float)
    dm = Demodulator(t_s, rpm, revs_per_window)
    xd = dm.detrended(x)
    b = np.searchsorted(rpm_edges, dm.rpm_w, side="right") - 1
    nb = len(rpm_edges) - 1
    ok = (b >= 0) & (b < nb)
    ok[-1] = False
    amp = np.full((nb, len(orders)), np.nan)
    nper = np.bincount(b[ok], minlength=nb)
    for j, o in enumerate(orders):
        a = np.abs(dm.complex_amplitude(xd, o))
        s = np.bincount(b[ok], weights=a[ok], minlength=nb)
        amp[:, j] = np.where(nper > 0, s / np.maximum(nper, 1), np.nan)
    centres = 0.5 * (rpm_edges[:-1] + rpm_edges[1:])
    valid = orders[None, :] < max_valid_order(centres, fs)[:, None]
    return OrderMap(orders, centres, amp, valid)


# ----------------------------------------------------------------------------- rpm-tracking notch
@njit(cache=True)
def _notch_loop(x, w0, rho):
    """Biquad notch with per-sample centre w0[k] (rad/sample) and pole radius rho:
    H(z) = (1 - 2 cos w0 z^-1 + z^-2) / (1 - 2 rho cos w0 z^-1 + rho^2 z^-2), unity gain far from w0."""
    n = x.shape[0]
    y = np.empty(n)
    x1 = x2 = y1 = y2 = 0.0
    g = 1.0
    for k in range(n):
        c = np.cos(w0[k])
        # normalise the DC gain to 1: H(1) = (2 - 2c) / (1 - 2 rho c + rho^2)
        g = (1.0 - 2.0 * rho * c + rho * rho) / max(2.0 - 2.0 * c, 1e-12)
        if g > 1.0:
            g = 1.0
        yk = g * (x[k] - 2.0 * c * x1 + x2) + 2.0 * rho * c * y1 - rho * rho * y2
        x2 = x1
        x1 = x[k]
        y2 = y1
        y1 = yk
        y[k] = yk
    return y


def rpm_notch(x: np.ndarray, t_s: np.ndarray, rpm: np.ndarray, orders=(0.5, 1.0), *, bandwidth_hz: float = 6.0,
              zero_phase: bool = True, fs_hz: float | None = None) -> np.ndarray:
    """Remove the given engine orders with rpm-tracking notches (4.6: the thesis used two, at orders 1
    and 0.5). Each notch sits at the folded frequency fold(o rpm/60) so that aliased orders are notched
    where they appear. zero_phase runs the cascade forward and backward (offline analysis); the causal
    single pass is what an on-line sensor correction would use."""
    fs = fs_hz or float(1.0 / np.median(np.diff(t_s)))
    rho = float(np.exp(-np.pi * bandwidth_hz / fs))
    y = np.asarray(x, float).copy()
    mean = y.mean()
    y -= mean
    for o in orders:
        w0 = 2 * np.pi * fold_frequency(o * np.asarray(rpm, float) / 60.0, fs) / fs
        w0 = np.clip(w0, 1e-3, np.pi - 1e-3)
        y = _notch_loop(y, w0, rho)
        if zero_phase:
            y = _notch_loop(y[::-1].copy(), w0[::-1].copy(), rho)[::-1].copy()
    return y + mean
