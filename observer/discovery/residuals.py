"""Residual statistics: what is left in a residual that a correct model would not leave.

A residual here is any per-sample error series e_k: an observer innovation (measured minus predicted
measurement), a prediction error, or a log-only consistency error (e.g. wheel speed times radius minus
GPS speed). For a correct model and sensor description it is white, zero-mean, unrelated to the
inputs and to the position on the lap, and its NIS follows chi-square. Each function below tests one
of those properties and returns numbers, never a verdict; the cause library (causes.py) turns them
into scores.

Whiteness (Box and Pierce 1970; Ljung and Box 1978):
    r_k = sum_t (e_t - m)(e_{t+k} - m) / sum_t (e_t - m)^2                (biased ACF, FFT)
    Q   = n (n + 2) sum_{k=1..h} r_k^2 / (n - k)   ~  chi2(h - fitted)    under whiteness
Implemented here with numpy FFT and scipy.stats.chi2 (no statsmodels: the statistic is three lines, and
a 30 MB dependency for it is not worth it).

Cross-correlation with significance bounds: the normalised CCF rho_xy(k); for two independent series
its variance is (Bartlett 1946) var(rho_k) ~ (1/n) sum_j r_xx(j) r_yy(j), which reduces to 1/n when either
is white. Bounds are +-z_{1-alpha/2} sqrt(var).

800 Hz residuals of a smooth model are coloured at short lags by the sensors' own filtering; whiteness
is therefore tested after decimation to the bandwidth of interest (``decimate`` argument), and the
lags are stated in seconds.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats


# ----------------------------------------------------------------------------- autocorrelation / whiteness
def autocorrelation(x: np.ndarray, max_lag: int, demean: bool = True) -> np.ndarray:
    """Biased sample autocorrelation r_0..r_max_lag (r_0 = 1), FFT with zero padding (no wrap-around).
    demean=False takes moments about zero (the null of an innovation: zero-mean and white)."""
    x = np.asarray(x, float)
    if demean:
        x = x - x.mean()
    n = len(x)
    if n < 2:
        raise ValueError("autocorrelation needs at least 2 samples")
    max_lag = int(min(max_lag, n - 1))
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfft(x, nfft)
    ac = np.fft.irfft(f * np.conj(f), nfft)[: max_lag + 1]
    if ac[0] <= 0:
        return np.zeros(max_lag + 1)
    return ac / ac[0]


@dataclass(frozen=True)
class LjungBox:
    q: float
    lags: int
    dof: int
    p_value: float

    def white(self, alpha: float = 0.05) -> bool:
        return self.p_value >= alpha


def ljung_box(x: np.ndarray, lags: int = 20, fitted_params: int = 0, decimate: int = 1,
              demean: bool = True) -> LjungBox:
    """Ljung-Box Q over lags 1..lags of x[::decimate]; dof = lags - fitted_params (module docstring).
    demean=False tests "zero-mean and white" (a bias then shows as correlation at every lag)."""
    x = np.asarray(x, float)[:: max(1, int(decimate))]
    n = len(x)
    if n <= lags + 1:
        raise ValueError(f"ljung_box: {n} samples is too few for {lags} lags")
    r = autocorrelation(x, lags, demean=demean)[1:]
    k = np.arange(1, lags + 1)
    q = float(n * (n + 2) * np.sum(r**2 / (n - k)))
    dof = max(1, lags - int(fitted_params))
    return LjungBox(q, lags, dof, float(stats.chi2.sf(q, dof)))


# ----------------------------------------------------------------------------- cross-correlation and delay
@dataclass(frozen=True)
class CrossCorrelation:
    lags: np.ndarray          # integer lags k: rho(k) = corr(x_t, y_{t+k}); k > 0 means y lags x
    rho: np.ndarray
    bound: float              # two-sided significance bound (same for every lag)
    fs_hz: float

    @property
    def lags_s(self) -> np.ndarray:
        return self.lags / self.fs_hz

    def peak(self) -> tuple[int, float]:
        i = int(np.argmax(np.abs(self.rho)))
        return int(self.lags[i]), float(self.rho[i])

    def significant(self) -> np.ndarray:
        return np.abs(self.rho) > self.bound


def cross_correlation(x: np.ndarray, y: np.ndarray, max_lag: int, fs_hz: float = 1.0,
                      alpha: float = 0.05, with_bound: bool = True) -> CrossCorrelation:
    """Normalised CCF rho(k) = corr(x_t, y_{t+k}), k = -max_lag..max_lag, by FFT, with the Bartlett
    bound for independent series (module docstring)."""
    x = np.asarray(x, float) - np.mean(x)
    y = np.asarray(y, float) - np.mean(y)
    n = len(x)
    if len(y) != n:
        raise ValueError("cross_correlation: x and y differ in length")
    max_lag = int(min(max_lag, n - 1))
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    cxy = np.fft.irfft(np.conj(np.fft.rfft(x, nfft)) * np.fft.rfft(y, nfft), nfft)
    lags = np.arange(-max_lag, max_lag + 1)
    c = np.concatenate([cxy[-max_lag:], cxy[: max_lag + 1]]) if max_lag > 0 else cxy[:1]
    den = np.sqrt(np.sum(x * x) * np.sum(y * y))
    rho = c / den if den > 0 else np.zeros_like(c)
    if with_bound:
        m = min(max_lag, n - 1, 200)
        rxx, ryy = autocorrelation(x, m), autocorrelation(y, m)
        var = (1.0 + 2.0 * np.sum(rxx[1:] * ryy[1:])) / n
    else:
        var = 1.0 / n
    z = stats.norm.ppf(1 - alpha / 2)
    return CrossCorrelation(lags, rho, float(z * np.sqrt(max(var, 1.0 / n))), float(fs_hz))


def estimate_delay_s(reference: np.ndarray, delayed: np.ndarray, fs_hz: float, max_delay_s: float,
                     *, differentiate: bool = True, decimate: int = 1) -> tuple[float, float]:
    """Delay of ``delayed`` behind ``reference`` (s, positive = delayed later) and the peak correlation.

    Smooth signals (speeds) have broad CCF peaks; their first differences are close to white, so the
    CCF of the differences peaks sharply at the delay (prewhitening by differencing). The integer peak
    is refined by a parabola through its neighbours (sub-sample resolution). ``decimate`` thins signals
    that are already low-passed well below fs / (2 decimate) (speed: the parabola keeps the resolution).
    """
    a = np.diff(reference) if differentiate else np.asarray(reference, float)
    b = np.diff(delayed) if differentiate else np.asarray(delayed, float)
    q = max(1, int(decimate))
    a, b, fs_hz = a[::q], b[::q], fs_hz / q
    max_lag = max(1, int(np.ceil(max_delay_s * fs_hz)))
    cc = cross_correlation(a, b, max_lag, fs_hz, with_bound=False)
    i = int(np.argmax(cc.rho))
    k = float(cc.lags[i])
    if 0 < i < len(cc.rho) - 1:
        y0, y1, y2 = cc.rho[i - 1], cc.rho[i], cc.rho[i + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            k += 0.5 * (y0 - y2) / den
    return k / fs_hz, float(cc.rho[i])


def estimate_shift_s(reference: np.ndarray, delayed: np.ndarray, fs_hz: float, max_delay_s: float,
                     mask: np.ndarray | None = None, *, step_s: float | None = None,
                     bandwidth_hz: float | None = None) -> tuple[float, float, float]:
    """Delay of ``delayed`` behind ``reference`` by least squares on the masked samples only:
        tau = argmin sum_{k in mask} (delayed_k - reference(t_k - tau))^2
    (reference interpolated; NaN samples dropped). Unlike a cross-correlation of zero-filled signals,
    the mask does not pull the estimate towards zero lag when the valid pieces are short (engine speed
    between gear changes). Coarse grid at ``step_s`` (default 2 samples), then golden section.
    Returns (tau, correlation of the aligned pair, standard error of tau). The standard error is the
    Gauss-Newton one, se^2 = s_res^2 / sum(a'^2), with the sample count thinned to the signals'
    bandwidth (``bandwidth_hz``; samples closer than 1/(2 B) are not independent): a smooth ramp with
    nothing to align gives a large se however good the fit looks."""
    from observer.discovery.fitting import golden_section
    a = np.asarray(reference, float)
    b = np.asarray(delayed, float)
    n = len(a)
    t = np.arange(n) / fs_hz
    m = np.isfinite(b) if mask is None else (np.asarray(mask, bool) & np.isfinite(b))
    fa = np.isfinite(a)
    a0 = np.where(fa, a, 0.0)
    idx = np.flatnonzero(m)
    if len(idx) < 10:
        return 0.0, 0.0, float("inf")

    def cost(tau):
        ts = t[idx] - tau
        ai = np.interp(ts, t, a0)
        ok = np.interp(ts, t, fa.astype(float)) > 0.999
        if ok.sum() < 10:
            return np.inf
        d = b[idx][ok] - ai[ok]
        return float(np.mean((d - d.mean()) ** 2))

    step = step_s or 2.0 / fs_hz
    grid = np.arange(-max_delay_s, max_delay_s + step / 2, step)
    costs = np.array([cost(g) for g in grid])
    j = int(np.argmin(costs))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    tau = golden_section(cost, lo, hi, tol=0.05 / fs_hz, passes=40).x if hi > lo else grid[j]
    ts = t[idx] - tau
    ok = np.interp(ts, t, fa.astype(float)) > 0.999
    ai = np.interp(ts, t, a0)[ok]
    bi = b[idx][ok]
    rho = float(np.corrcoef(ai, bi)[0, 1]) if ok.sum() > 2 and np.std(ai) > 0 and np.std(bi) > 0 else 0.0
    slope = np.gradient(np.interp(ts, t, a0), 1.0 / fs_hz)[ok]
    res = (bi - bi.mean()) - (ai - ai.mean())
    thin = max(1.0, fs_hz / (2.0 * bandwidth_hz)) if bandwidth_hz else 1.0
    den = float(np.sum(slope * slope)) / thin
    se = float(np.sqrt(np.mean(res * res) / den)) if den > 0 else float("inf")
    return float(tau), rho, se


# ----------------------------------------------------------------------------- NIS
@dataclass(frozen=True)
class NisCheck:
    mean_nis: float
    dof: int
    n: int
    mean_bounds: tuple[float, float]      # two-sided bounds on the mean NIS (chi2(n dof) / n)
    sample_bounds: tuple[float, float]    # per-sample chi2(dof) bounds
    fraction_inside: float                # of samples within sample_bounds (expected 1 - alpha)

    @property
    def consistent(self) -> bool:
        return self.mean_bounds[0] <= self.mean_nis <= self.mean_bounds[1]


def nis_check(nis: np.ndarray, dof: int, alpha: float = 0.05, decimate: int = 1) -> NisCheck:
    """NIS eps_k = nu_k^T S_k^-1 nu_k against chi-square (Bar-Shalom et al. 2001, 5.4).

    The mean over N samples is tested against chi2(N dof)/N; successive 800 Hz NIS values are
    correlated, so pass ``decimate`` ~ the innovation correlation length for an honest N.
    """
    e = np.asarray(nis, float)[:: max(1, int(decimate))]
    e = e[np.isfinite(e)]
    n = len(e)
    if n == 0:
        raise ValueError("nis_check: no finite NIS values")
    lo_m = stats.chi2.ppf(alpha / 2, n * dof) / n
    hi_m = stats.chi2.ppf(1 - alpha / 2, n * dof) / n
    lo_s, hi_s = stats.chi2.ppf(alpha / 2, dof), stats.chi2.ppf(1 - alpha / 2, dof)
    inside = float(np.mean((e >= lo_s) & (e <= hi_s)))
    return NisCheck(float(e.mean()), int(dof), n, (float(lo_m), float(hi_m)), (float(lo_s), float(hi_s)), inside)


# ----------------------------------------------------------------------------- trends
@dataclass(frozen=True)
class Trend:
    bias: float          # robust level at the centre time
    drift_per_s: float   # robust slope
    drift_se: float      # standard error of the slope (from the Huber-weighted fit)
    scale: float         # robust residual scale (MAD * 1.4826)

    @property
    def drift_z(self) -> float:
        return self.drift_per_s / self.drift_se if self.drift_se > 0 else 0.0


def robust_trend(t_s: np.ndarray, x: np.ndarray, *, huber_k: float = 1.345, iterations: int = 20,
                 decimate: int = 1) -> Trend:
    """Bias and drift by a Huber IRLS line x = b + d (t - t_mid); robust to spikes (kerbs, gear changes).

    ``decimate`` thins correlated samples so that drift_se is not overconfident.
    """
    t = np.asarray(t_s, float)[:: max(1, decimate)]
    y = np.asarray(x, float)[:: max(1, decimate)]
    tc = t - 0.5 * (t[0] + t[-1])
    A = np.column_stack([np.ones_like(tc), tc])
    w = np.ones_like(y)
    coef = np.zeros(2)
    scale = 1.0
    for _ in range(iterations):
        sw = np.sqrt(w)
        coef, *_ = np.linalg.lstsq(A * sw[:, None], y * sw, rcond=None)
        r = y - A @ coef
        scale = 1.4826 * np.median(np.abs(r - np.median(r))) or (np.std(r) or 1.0)
        u = np.abs(r) / (huber_k * scale)
        w_new = np.where(u <= 1, 1.0, 1.0 / np.maximum(u, 1e-12))
        if np.allclose(w_new, w, atol=1e-6):
            break
        w = w_new
    r = y - A @ coef
    dof = max(1, len(y) - 2)
    s2 = np.sum(w * r * r) / dof
    cov = s2 * np.linalg.pinv((A * w[:, None]).T @ A)
    return Trend(float(coef[0]), float(coef[1]), float(np.sqrt(max(cov[1, 1], 0.0))), float(scale))


# ----------------------------------------------------------------------------- bins
@dataclass(frozen=True)
class Binned:
    edges: np.ndarray
    centres: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    count: np.ndarray
    f_stat: float       # one-way ANOVA of x across bins
    p_value: float
    slope: float        # least-squares slope of x on the binning variable (what a linear term would fit)

    @property
    def spread(self) -> float:
        """Range of the bin means over well-filled bins (a size of the dependence)."""
        ok = self.count >= max(10, 0.01 * self.count.sum())
        return float(np.nanmax(self.mean[ok]) - np.nanmin(self.mean[ok])) if ok.sum() >= 2 else 0.0


def bin_by(x: np.ndarray, by: np.ndarray, edges: np.ndarray | int = 12, *, decimate: int = 1) -> Binned:
    """Mean/std/count of x in bins of ``by`` and a one-way ANOVA F test of "x depends on by"
    (decimate thins correlated samples so the F test's sample count is honest)."""
    x = np.asarray(x, float)[:: max(1, decimate)]
    b = np.asarray(by, float)[:: max(1, decimate)]
    ok = np.isfinite(x) & np.isfinite(b)
    x, b = x[ok], b[ok]
    if isinstance(edges, int):
        qs = np.quantile(b, np.linspace(0, 1, edges + 1)) if len(b) else np.zeros(edges + 1)
        edges = np.unique(qs)
    edges = np.asarray(edges, float)
    nb = len(edges) - 1
    which = np.clip(np.searchsorted(edges, b, side="right") - 1, 0, max(nb - 1, 0))
    count = np.bincount(which, minlength=nb).astype(float)
    s1 = np.bincount(which, weights=x, minlength=nb)
    s2 = np.bincount(which, weights=x * x, minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = s1 / count
        std = np.sqrt(np.maximum(s2 / count - mean**2, 0.0))
    filled = count >= 2
    k = int(filled.sum())
    n = int(count[filled].sum())
    f_stat, p = 0.0, 1.0
    if k >= 2 and n > k:
        grand = x.mean()
        ss_between = float(np.sum(count[filled] * (mean[filled] - grand) ** 2))
        ss_within = float(np.sum(s2[filled] - count[filled] * mean[filled] ** 2))
        if ss_within > 0:
            f_stat = (ss_between / (k - 1)) / (ss_within / (n - k))
            p = float(stats.f.sf(f_stat, k - 1, n - k))
    slope = float(np.polyfit(b, x, 1)[0]) if len(b) > 2 and np.ptp(b) > 0 else 0.0
    return Binned(edges, 0.5 * (edges[:-1] + edges[1:]), mean, std, count, float(f_stat), p, slope)


# ----------------------------------------------------------------------------- lap-distance averages
@dataclass(frozen=True)
class LapProfile:
    centres: np.ndarray        # lap fraction 0..1
    mean: np.ndarray           # across laps
    per_lap: np.ndarray        # laps x bins
    split_half_corr: float     # corr(mean of even laps, mean of odd laps): ~1 if it repeats with position
    repeat_fraction: float     # var(profile) / var(x): share of the residual that belongs to the track


def lap_distance_average(x: np.ndarray, frac: np.ndarray, lap_id: np.ndarray, nbins: int = 200) -> LapProfile:
    """Average of x against lap position (frac 0..1 from laps.lap_fraction), per lap and across laps.

    What repeats with position belongs to the track (elevation, bumps, kerbs, a corner's grade): a
    residual whose even-lap and odd-lap profiles agree (split_half_corr near 1) and which explains a
    large share of the variance is a track effect, not noise.
    """
    ok = np.isfinite(frac) & (lap_id >= 0) & np.isfinite(x)
    ids = np.unique(lap_id[ok])
    edges = np.linspace(0, 1, nbins + 1)
    per = np.full((len(ids), nbins), np.nan)
    for j, lid in enumerate(ids):
        m = ok & (lap_id == lid)
        b = np.clip((frac[m] * nbins).astype(int), 0, nbins - 1)
        cnt = np.bincount(b, minlength=nbins)
        s = np.bincount(b, weights=x[m], minlength=nbins)
        with np.errstate(invalid="ignore", divide="ignore"):
            per[j] = np.where(cnt > 0, s / np.maximum(cnt, 1), np.nan)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # bins no lap visited: NaN, by design
        mean = np.nanmean(per, axis=0) if len(ids) else np.full(nbins, np.nan)
        a = np.nanmean(per[0::2], axis=0) if len(ids) >= 2 else mean
        b = np.nanmean(per[1::2], axis=0) if len(ids) >= 2 else mean
    corr = float("nan")
    if len(ids) >= 2:
        good = np.isfinite(a) & np.isfinite(b)
        if good.sum() > 3 and np.std(a[good]) > 0 and np.std(b[good]) > 0:
            corr = float(np.corrcoef(a[good], b[good])[0, 1])
    vx = float(np.var(x[ok])) if ok.any() else 0.0
    rep = float(np.nanvar(mean) / vx) if vx > 0 and np.isfinite(mean).any() else 0.0
    return LapProfile(0.5 * (edges[:-1] + edges[1:]), mean, per, corr, min(rep, 1.0))


# ----------------------------------------------------------------------------- spectrum
@dataclass(frozen=True)
class Spectrum:
    f_hz: np.ndarray
    psd: np.ndarray

    def peaks(self, n: int = 5, min_prominence: float = 10.0) -> list[tuple[float, float]]:
        """(frequency, PSD ratio to the local median floor) of the n strongest narrow peaks."""
        from scipy.ndimage import median_filter
        floor = median_filter(self.psd, size=max(5, len(self.psd) // 40), mode="nearest")
        ratio = self.psd / np.maximum(floor, 1e-300)
        is_peak = np.r_[False, (ratio[1:-1] > ratio[:-2]) & (ratio[1:-1] >= ratio[2:]), False]
        idx = np.flatnonzero(is_peak & (ratio > min_prominence) & (self.f_hz > 0))
        idx = idx[np.argsort(ratio[idx])[::-1][:n]]
        return [(float(self.f_hz[i]), float(ratio[i])) for i in idx]


def residual_spectrum(x: np.ndarray, fs_hz: float, segment_s: float = 1.0) -> Spectrum:
    """Welch PSD (Hann, 50 % overlap) of a residual."""
    from scipy.signal import welch
    nper = int(min(len(x), max(16, round(segment_s * fs_hz))))
    f, p = welch(np.asarray(x, float), fs=fs_hz, nperseg=nper)
    return Spectrum(f, p)


# ----------------------------------------------------------------------------- one-stop summary
@dataclass
class ResidualSummary:
    channel: str
    rms: float
    trend: Trend
    whiteness: LjungBox
    spectrum_peaks: list[tuple[float, float]]
    bins: dict[str, Binned]
    lap_profile: LapProfile | None
    cross: dict[str, tuple[float, float, float]]   # name -> (peak lag s, rho, bound)

    def as_dict(self) -> dict:
        d = {
            "channel": self.channel, "rms": self.rms,
            "bias": self.trend.bias, "drift_per_s": self.trend.drift_per_s, "drift_z": self.trend.drift_z,
            "ljung_box_q": self.whiteness.q, "ljung_box_p": self.whiteness.p_value,
            "spectrum_peaks_hz": [[f, r] for f, r in self.spectrum_peaks],
            "bins": {k: {"f": b.f_stat, "p": b.p_value, "spread": b.spread, "slope": b.slope}
                     for k, b in self.bins.items()},
            "cross": {k: {"lag_s": v[0], "rho": v[1], "bound": v[2]} for k, v in self.cross.items()},
        }
        if self.lap_profile is not None:
            d["lap_split_half_corr"] = self.lap_profile.split_half_corr
            d["lap_repeat_fraction"] = self.lap_profile.repeat_fraction
        return d


def summarise(channel: str, e: np.ndarray, t_s: np.ndarray, fs_hz: float, *,
              by: dict[str, np.ndarray] | None = None, others: dict[str, np.ndarray] | None = None,
              frac: np.ndarray | None = None, lap_id: np.ndarray | None = None,
              whiteness_hz: float = 20.0, max_lag_s: float = 0.5) -> ResidualSummary:
    """Every statistic above for one residual channel. ``by``: binning variables (roll, ay, speed);
    ``others``: inputs and other channels to cross-correlate with; whiteness tested at ~whiteness_hz."""
    dec = max(1, int(round(fs_hz / (2 * whiteness_hz))))
    ok = np.isfinite(e)
    e0 = np.where(ok, e - np.mean(e[ok]), 0.0)    # zero-filled for the time-aligned cross-correlations
    trend = robust_trend(t_s[ok], e[ok], decimate=dec)
    # whiteness and spectrum on the defined samples only, joined (a residual defined on straights only
    # has a few joins; zero-filling the gaps instead would itself look coloured)
    lb = ljung_box(e[ok], lags=20, decimate=dec)
    peaks = residual_spectrum(e[ok], fs_hz).peaks()
    bins = {k: bin_by(e, v, decimate=dec) for k, v in (by or {}).items()}
    cross = {}
    for k, v in (others or {}).items():
        cc = cross_correlation(e0[::dec], np.nan_to_num(v)[::dec], int(max_lag_s * fs_hz / dec), fs_hz / dec)
        lag, rho = cc.peak()
        cross[k] = (lag / cc.fs_hz, rho, cc.bound)
    prof = lap_distance_average(e, frac, lap_id) if frac is not None and lap_id is not None else None
    return ResidualSummary(channel, float(np.sqrt(np.mean(e[ok] ** 2))), trend, lb, peaks, bins, prof, cross)
