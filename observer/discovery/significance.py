"""Is a held-out gain real? Lap-block bootstrap, and the fit-% and RMSE metrics.

Samples within a lap are strongly correlated (the same corners, the same gear changes), so the unit of
evidence is the lap, never the sample. For held-out laps l = 1..L with errors before and after a model
extension, the per-lap gain is
    d_l = RMSE_before_l - RMSE_after_l          (RMSE_l = sqrt(mean_{k in l} e_k^2))
and the statistic is the mean gain dbar. The lap-block bootstrap resamples whole laps with replacement
B times:
    confidence = P*(dbar* > 0)                  (share of resamples in which the extension helps)
    p_value    = P*(dbar* - dbar >= dbar)       (bootstrap test of H0: E d = 0, the resampled
                                                 statistic recentred on the null; Efron & Tibshirani 16.4)
With few laps the bootstrap distribution is coarse (L laps have at most C(2L-1, L) distinct resamples);
``blocks`` may then be whole sectors of laps (each block still a contiguous piece of one lap), which
the caller states in its evidence.

Fit % (as MATLAB's compare / the issue):  fit = 100 (1 - ||y - y_hat||_2 / ||y - mean(y)||_2),
2-norms over the samples evaluated; 100 is a perfect fit, 0 is no better than the mean, negative is
worse than the mean.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def rmse(e: np.ndarray) -> float:
    e = np.asarray(e, float)
    e = e[np.isfinite(e)]
    return float(np.sqrt(np.mean(e * e))) if len(e) else float("nan")


def fit_percent(y: np.ndarray, y_hat: np.ndarray) -> float:
    """100 (1 - ||y - y_hat||_2 / ||y - mean(y)||_2) (module docstring)."""
    y = np.asarray(y, float)
    y_hat = np.asarray(y_hat, float)
    ok = np.isfinite(y) & np.isfinite(y_hat)
    y, y_hat = y[ok], y_hat[ok]
    den = np.linalg.norm(y - y.mean())
    if den == 0:
        return float("nan")
    return float(100.0 * (1.0 - np.linalg.norm(y - y_hat) / den))


@dataclass(frozen=True)
class GainTest:
    before: float            # pooled held-out RMSE before the extension
    after: float             # pooled held-out RMSE after
    mean_gain: float         # mean per-block RMSE gain (before - after)
    per_block_gain: tuple[float, ...]
    confidence: float        # P*(mean gain > 0), 0..1
    p_value: float           # bootstrap p of H0: no gain
    n_blocks: int
    n_boot: int

    @property
    def relative_gain(self) -> float:
        return (self.before - self.after) / self.before if self.before > 0 else 0.0


def block_bootstrap_gain(e_before: np.ndarray, e_after: np.ndarray, blocks: np.ndarray, *,
                         n_boot: int = 2000, seed: int = 0) -> GainTest:
    """Lap-block bootstrap of the held-out RMSE gain (module docstring).

    e_before, e_after: per-sample errors of the affected channel(s) before and after (same samples);
    blocks: per-sample block id (the held-out lap index; negative = not held out, ignored).
    """
    e_b = np.asarray(e_before, float)
    e_a = np.asarray(e_after, float)
    blk = np.asarray(blocks)
    ok = (blk >= 0) & np.isfinite(e_b) & np.isfinite(e_a)
    ids = np.unique(blk[ok])
    if len(ids) == 0:
        raise ValueError("block_bootstrap_gain: no held-out samples")
    # per-block sums of squares and counts, so resamples are cheap
    inv = np.searchsorted(ids, blk[ok])
    n = np.bincount(inv, minlength=len(ids)).astype(float)
    sb = np.bincount(inv, weights=e_b[ok] ** 2, minlength=len(ids))
    sa = np.bincount(inv, weights=e_a[ok] ** 2, minlength=len(ids))
    d = np.sqrt(sb / n) - np.sqrt(sa / n)
    dbar = float(d.mean())
    rng = np.random.default_rng(seed)
    L = len(ids)
    pick = rng.integers(0, L, size=(n_boot, L))
    dstar = d[pick].mean(axis=1)
    if np.ptp(d) == 0:   # every block agrees exactly: the bootstrap is degenerate
        conf = 1.0 if dbar > 0 else 0.0
        p = 0.0 if dbar > 0 else 1.0
    else:
        conf = float(np.mean(dstar > 0))
        p = float((1 + np.sum(dstar - dbar >= dbar)) / (n_boot + 1))
    return GainTest(float(np.sqrt(sb.sum() / n.sum())), float(np.sqrt(sa.sum() / n.sum())), dbar,
                    tuple(float(v) for v in d), conf, p, L, n_boot)


def sector_blocks(lap_id: np.ndarray, frac: np.ndarray, sectors: int) -> np.ndarray:
    """Block ids that cut each lap into ``sectors`` contiguous pieces by lap fraction (for few laps)."""
    lap_id = np.asarray(lap_id)
    sec = np.clip(np.floor(np.nan_to_num(frac, nan=0.0) * sectors), 0, sectors - 1).astype(int)
    return np.where(lap_id >= 0, lap_id * sectors + sec, -1)
