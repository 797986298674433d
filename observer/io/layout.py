"""How the logger's channels map onto logger_2d.dbc frames, and which frames make a tick.

* the tick frame is the message carrying ``logger_time_s`` (LOG_TICK): one per 800 Hz tick;
* fast frames have GenMsgCycleTime equal to the sample period: a tick is complete when all of
  them have arrived after its tick frame;
* every other message is a slow frame (GPS, gear): its channels hold their last value.

Every channel of channels.yaml must be carried by exactly one frame, and every logger signal
except ``logger_time_s`` must be a channel; otherwise DbcError names the DBC and the signal.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from observer.io.channels import ChannelSet, load_channels
from observer.io.dbc import DbcCodec, DbcError, FrameCodec, cached_codec, logger_dbc_path

TICK_SIGNAL = "logger_time_s"


@dataclass(frozen=True)
class LoggerLayout:
    codec: DbcCodec
    channels: ChannelSet
    tick: FrameCodec
    fast: tuple[FrameCodec, ...]
    slow: tuple[FrameCodec, ...]
    channel_index: dict[int, tuple[int, ...]]  # frame id -> channel positions of its signals
    quantum: np.ndarray                         # per channel: DBC resolution (one step)

    @property
    def frame_ids(self) -> set[int]:
        return set(self.codec.by_id)

    def frame_of(self, channel: str) -> FrameCodec:
        return self.codec.signal_owner[channel]


def build_layout(codec: DbcCodec, channels: ChannelSet) -> LoggerLayout:
    src = codec.path
    tick = [c for c in codec.codecs if TICK_SIGNAL in c.signal_names]
    if len(tick) != 1 or tick[0].signal_names != (TICK_SIGNAL,):
        raise DbcError(f"{src}: expected exactly one message carrying only signal {TICK_SIGNAL!r}")
    tick = tick[0]
    period_ms = channels.period_s * 1000.0
    fast, slow, index = [], [], {}
    quantum = np.full(len(channels), np.nan)
    ch_index = channels.index
    for c in codec.codecs:
        if c is tick:
            continue
        if c.cycle_time_s is None:
            raise DbcError(f"{src}: message {c.name} has no GenMsgCycleTime")
        is_fast = abs(c.cycle_time_s * 1000.0 - period_ms) < 1e-9
        (fast if is_fast else slow).append(c)
        idx = []
        for spec in c.signals:
            if spec.name not in ch_index:
                raise DbcError(f"{src}: message {c.name} signal {spec.name!r} is not a channel of {channels.source}")
            j = ch_index[spec.name]
            if not np.isnan(quantum[j]):
                raise DbcError(f"{src}: channel {spec.name!r} is carried by more than one message")
            quantum[j] = spec.scale
            idx.append(j)
        index[c.frame_id] = tuple(idx)
    missing = [n for n, j in ch_index.items() if np.isnan(quantum[j])]
    if missing:
        raise DbcError(f"{src}: channels not carried by any message: {', '.join(missing)}")
    if not fast:
        raise DbcError(f"{src}: no fast frame (GenMsgCycleTime = {period_ms} ms)")
    return LoggerLayout(codec, channels, tick, tuple(fast), tuple(slow), index, quantum)


@lru_cache(maxsize=4)
def _cached(path: str, channels_source: str) -> LoggerLayout:
    channels = load_channels(None if channels_source == "" else channels_source)
    return build_layout(cached_codec(path), channels)


def logger_layout(dbc_path: str | Path | None = None, channels: ChannelSet | None = None) -> LoggerLayout:
    """Layout of the logger DBC (default can_dbc/logger_2d.dbc) against channels (default channels.yaml)."""
    path = str(Path(dbc_path) if dbc_path else logger_dbc_path())
    if channels is None:
        return _cached(path, "")
    return build_layout(cached_codec(path), channels)
