"""What every candidate cause gets to look at: the logs, their laps and the training / held-out split.

Blocks: the unit of resampling in the significance test is a held-out lap (ids unique across logs:
``1000 * log_index + lap``). A log without two complete laps (a coast-down, a straight-line run) is cut
into ``fallback_pieces`` contiguous pieces of equal time that stand in for laps, alternately training
and held out; the evidence then says "pieces" instead of "laps".

The observer hook: ``LogContext.innovations`` is filled by observer/discovery/innovations.py when the
observer (issue 7) can run on the log; until then it is None and only log-only causes are scored.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from observer.discovery.laps import Lap, detect_laps, lap_fraction, lap_ids, split_laps, wheel_distance_m
from observer.discovery.logdata import LogData, LogError
from observer.discovery.settings import Settings
from observer.discovery.signals import straight_mask


@dataclass
class LogContext:
    index: int
    log: LogData
    laps: list[Lap]
    lap_id: np.ndarray          # per sample: complete-lap (or piece) index, -1 outside
    train: np.ndarray           # bool per sample
    held: np.ndarray            # bool per sample
    frac: np.ndarray            # lap fraction 0..1 (NaN outside complete laps)
    straight: np.ndarray
    straight_how: str
    unit: str                   # "laps" or "pieces"
    innovations: object | None = None      # observer.discovery.innovations.Innovations
    cache: dict = field(default_factory=dict)

    @property
    def block(self) -> np.ndarray:
        """Bootstrap block id per held-out sample (-1 elsewhere), unique across logs."""
        return np.where(self.held, 1000 * self.index + self.lap_id, -1)

    @property
    def fs_hz(self) -> float:
        return self.log.fs_hz


@dataclass
class Context:
    logs: list[LogContext]
    settings: Settings

    def units(self) -> str:
        return "laps" if all(lc.unit == "laps" for lc in self.logs) else "laps/pieces"


def _pieces(log: LogData, k: int) -> list[Lap]:
    edges = np.linspace(0, log.n, k + 1).astype(int)
    t = log.t_s
    return [Lap(j, int(edges[j]), int(edges[j + 1]), float(t[edges[j]]), float(t[edges[j + 1] - 1]), True)
            for j in range(k)]


def build_log_context(index: int, log: LogData, settings: Settings, *, split: str | None = None,
                      fallback_pieces: int = 8) -> LogContext:
    split = split or settings.decision.split
    unit = "laps"
    try:
        laps = detect_laps(log, wheel_radius_m=settings.nominal.wheel_radius_rear_m)
        if sum(lp.complete for lp in laps) < 2:
            raise LogError("fewer than 2 complete laps")
    except LogError:
        laps, unit = _pieces(log, fallback_pieces), "pieces"
    train_l, held_l = split_laps(laps, scheme=split)
    lid = lap_ids(laps, log.n)
    train = np.isin(lid, [lp.index for lp in train_l])
    held = np.isin(lid, [lp.index for lp in held_l])
    s = wheel_distance_m(log, settings.nominal.wheel_radius_rear_m) if "wheel_rear_radps" in log.columns \
        else np.cumsum(log["gps_speed_mps"]) / log.fs_hz
    frac = lap_fraction(laps, s)
    straight, how = straight_mask(log, settings)
    return LogContext(index, log, laps, lid, train, held, frac, straight, how, unit)


def build_context(logs: list[LogData], settings: Settings, **kw) -> Context:
    return Context([build_log_context(i, lg, settings, **kw) for i, lg in enumerate(logs)], settings)
