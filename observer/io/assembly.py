"""Assemble one Sample per 800 Hz logger tick from that tick's frames.

Why a tick frame: the fast frames carry four 16-bit channels each and have no spare bits for a
counter (thesis 6.3), and CAN gives no sample time. So the sensor interface opens each tick with
LOG_TICK (the logger sample time, lowest ID so it also wins arbitration first), then any due slow
frame, then the four fast frames, in ID order. The receiver:

* opens a tick on LOG_TICK (closing any open tick first: its missing frames are flagged);
* files each following frame into the open tick; a frame later than ``late_after_s`` after the
  tick frame (CAN receive timestamps) is used but flags the sample LATE;
* closes the tick as soon as all fast frames are in (lowest latency), or on the next LOG_TICK, or
  when no frame has arrived for ``idle_close_s`` (``poll``);
* a fast frame with no open tick (its tick already closed) or a duplicate in the same tick is late:
  counted and dropped, never attached to a tick it does not belong to;
* slow frames update held values whenever they arrive; their channels are fresh in the tick they
  arrive in (or the next one, if between ticks).

Never invented: a sample whose frame is missing keeps the last received values for those channels,
marks them not fresh and sets FLAG_MISSING_FRAME. A value outside the channels.yaml range is not
used either: the channel holds its last good value, is not fresh, and FLAG_OUT_OF_RANGE is set
(the bad value is in the event log). So a non-fresh channel always holds its previous value. Unknown IDs, wrong DLC, decode errors and values
outside channels.yaml ranges are counted (``AssemblyCounters``) and reported through ``on_event``;
none of them stops the assembler.

Speed (the 800 Hz path, five or six frames a tick): frames are dispatched by ID through one dict
of per-frame entries; a frame is decoded by its codec's generated struct decoder
(observer/io/dbc.py) and filed by a generated range-check-and-store function (``_compile_store``);
values are kept in a Python list and freshness as an int bit mask (bit j = channel j), turned into
the Sample's numpy arrays once per tick (the bool array from a small cache by mask).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import can
import numpy as np

from observer.api import (FLAG_LATE_FRAME, FLAG_MISSING_FRAME, FLAG_OUT_OF_RANGE, FLAG_TICK_GAP,
                          Sample)
from observer.io.codegen import compile_function, literal
from observer.io.layout import LoggerLayout

_TIME_WRAP_S = (1 << 32) * 1e-5  # logger_time_s is uint32 at 10 us


@dataclass
class AssemblyCounters:
    frames_in: int = 0
    unknown_id: int = 0
    wrong_dlc: int = 0
    decode_errors: int = 0
    error_frames: int = 0
    ignored: int = 0             # frames of other known DBCs (e.g. our own outputs)
    out_of_range: int = 0
    out_of_range_by_channel: dict[str, int] = field(default_factory=dict)
    missing_frames: int = 0
    late_frames: int = 0
    lost_ticks: int = 0
    tick_out_of_order: int = 0
    samples: int = 0
    flagged_samples: int = 0

    @property
    def bad_frames(self) -> int:
        return self.unknown_id + self.wrong_dlc + self.decode_errors

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["bad_frames"] = self.bad_frames
        return d


EventSink = Callable[[str, str], None]  # (kind, message)


_TICK, _SLOW, _FAST = 0, 1, 2
_FRESH_CACHE_MAX = 4096   # distinct fresh masks kept as ready bool arrays (a clean log uses a handful)


class _Frame:
    """Per frame ID: what the assembler needs to file it, resolved once."""

    __slots__ = ("codec", "kind", "length", "extended", "decode", "file", "mask", "bit", "name", "precheck")

    def __init__(self, codec, kind: int, file, mask: int, bit: int):
        self.codec = codec
        self.kind = kind
        self.length = codec.length
        self.extended = codec.is_extended
        self.decode = codec.decode
        self.file = file       # file(payload, vals) -> (good_bits, bad); decodes as codec.decode does
        self.mask = mask       # fresh bits of this frame's channels
        self.bit = bit         # fast frames: bit in the tick's received mask
        self.name = codec.name
        self.precheck = not codec.compiled   # cantools can fail on a payload: try it before filing


def _compile_file(codec, positions: tuple[int, ...], lo: list[float], hi: list[float]):
    """file(payload, vals) -> (good_bits, bad): decode a frame and file its values into vals.

    Decoding is the codec's own generated arithmetic (FrameCodec.decode_source); a value inside
    [lo, hi] (channels.yaml) is stored and its bit set in good_bits; any other value (NaN
    included) is not stored and listed in bad as (position, value). A codec without a compiled
    layout decodes through FrameCodec.decode (cantools), with the same filing.
    """
    if codec.compiled:
        unpack, terms, namespace = codec.decode_source()
        lines = ["def file(data, vals):", f"    {unpack}"]
    else:
        terms, namespace = [f"v[{k}]" for k in range(len(positions))], {"_decode": codec.decode}
        lines = ["def file(data, vals):", "    v = _decode(bytes(data))"]
    lines += ["    good = 0", "    bad = None"]
    for k, j in enumerate(positions):
        lines += [f"    x = {terms[k]}",
                  f"    if {literal(float(lo[j]))} <= x <= {literal(float(hi[j]))}:",
                  f"        vals[{j}] = x",
                  f"        good |= {1 << j}",
                  "    else:",
                  "        if bad is None:",
                  "            bad = []",
                  f"        bad.append(({j}, x))"]
    lines.append("    return good, bad")
    fn = compile_function("file", "\n".join(lines) + "\n", namespace)
    fn.__doc__ = f"{codec.name}: decode, range-check and file into the held values (generated)."
    return fn


class TickAssembler:
    """Frames in, Samples out. Feed ``push(msg)``; call ``poll(now)`` when idle; ``flush()`` at the end."""

    def __init__(self, layout: LoggerLayout, *, late_after_s: float = 0.001, idle_close_s: float = 0.005,
                 ignore_ids: set[int] | frozenset[int] = frozenset(), on_event: EventSink | None = None):
        self.layout = layout
        ch = layout.channels
        self.period = ch.period_s
        self.late_after = late_after_s
        self.idle_close = idle_close_s
        self.ignore_ids = frozenset(ignore_ids)
        self.on_event = on_event or (lambda kind, text: None)
        self.index = ch.index
        n = len(ch)
        self._n = n
        self._vals: list[float] = [math.nan] * n         # held values, channels.yaml order
        self.lo = [float(c.min) for c in ch.channels]
        self.hi = [float(c.max) for c in ch.channels]
        self.names = ch.names
        self.counters = AssemblyCounters()
        self._tick_id = layout.tick.frame_id
        self._all_fast = (1 << len(layout.fast)) - 1
        self._frames: dict[int, _Frame] = {layout.tick.frame_id: _Frame(layout.tick, _TICK, None, 0, 0)}
        fast_bit = {c.frame_id: 1 << i for i, c in enumerate(layout.fast)}
        for c in layout.fast + layout.slow:
            pos = tuple(layout.channel_index[c.frame_id])
            mask = sum(1 << j for j in pos)
            kind = _FAST if c.frame_id in fast_bit else _SLOW
            self._frames[c.frame_id] = _Frame(c, kind, _compile_file(c, pos, self.lo, self.hi), mask,
                                              fast_bit.get(c.frame_id, 0))
        self._fast = tuple(self._frames[c.frame_id] for c in layout.fast)
        self._fresh_cache: dict[int, np.ndarray] = {}
        self._bits = 0              # fresh mask of the open tick
        self._pending_bits = 0      # slow channels received between ticks (fresh in the next tick)
        self._open = False
        self._oor = False
        self._pending_oor = False
        self._first_time: float | None = None
        self._last_tick: int | None = None
        self._wrap = 0.0
        self._last_raw_time: float | None = None
        self._last_rx: float = -math.inf

    @property
    def values(self) -> np.ndarray:
        """Current held value of every channel (a copy; channels.yaml order)."""
        return np.array(self._vals)

    # ------------------------------------------------------------------------------------------
    def push(self, msg: can.Message) -> list[Sample]:
        """File one received frame; returns the samples it completed (usually zero or one)."""
        c = self.counters
        c.frames_in += 1
        fid = msg.arbitration_id
        fr = self._frames.get(fid)
        if fr is None or msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id != fr.extended:
            self._not_a_logger_frame(msg, fr)
            return []
        data = msg.data
        if msg.dlc != fr.length or len(data) != fr.length:
            c.wrong_dlc += 1
            self.on_event("wrong_dlc", f"{fr.name} (0x{fid:X}): DLC {len(data)}, DBC says {fr.length}")
            return []
        if fr.precheck:
            try:
                fr.decode(bytes(data))
            except Exception as exc:  # a codec failure must never stop the daemon
                c.decode_errors += 1
                self.on_event("decode_error", f"{fr.name} (0x{fid:X}): {exc}")
                return []
        # (a compiled layout decodes any payload of the right length: filed below, in one pass)
        ts = msg.timestamp
        out: list[Sample] = []
        kind = fr.kind
        if self._open and ts - self._last_rx > self.idle_close and kind != _TICK:
            out = self._close()
        self._last_rx = ts
        if kind == _FAST:
            bit = fr.bit
            if not self._open or self._received & bit:
                c.late_frames += 1
                why = "its tick was already closed" if not self._open else "it arrived twice in one tick"
                self.on_event("late_frame", f"{fr.name} (0x{fid:X}) at t={ts:.6f} dropped: {why}")
                return out
            if ts - self._tick_ts > self.late_after:
                self._flags |= FLAG_LATE_FRAME
                c.late_frames += 1
                self.on_event("late_frame", f"{fr.name} (0x{fid:X}) {1e3 * (ts - self._tick_ts):.3f} ms after its tick")
            self._received |= bit
            good, bad = fr.file(data, self._vals)
            self._bits = (self._bits & ~fr.mask) | good
            if bad is not None:
                self._out_of_range(fr, fid, bad)
            if self._received == self._all_fast:
                if out:
                    out.extend(self._close())
                    return out
                return self._close()
            return out
        if kind == _TICK:
            if self._open:
                out = out + self._close()
            self._open_tick(fr.decode(data)[0], ts)
            return out
        # slow frame: fresh in the open tick, or in the next one if between ticks
        good, bad = fr.file(data, self._vals)
        if self._open:
            self._bits = (self._bits & ~fr.mask) | good
            if ts - self._tick_ts > self.late_after:
                self._flags |= FLAG_LATE_FRAME
        else:
            self._pending_bits = (self._pending_bits & ~fr.mask) | good
        if bad is not None:
            self._out_of_range(fr, fid, bad)
        return out

    def _not_a_logger_frame(self, msg: can.Message, fr: _Frame | None) -> None:
        """Error frames, frames of other known DBCs (ignored) and unknown IDs: counted, reported."""
        c = self.counters
        if msg.is_error_frame:
            c.error_frames += 1
            self.on_event("error_frame", f"error frame at t={msg.timestamp:.6f}")
        elif msg.arbitration_id in self.ignore_ids:
            c.ignored += 1
        else:
            c.unknown_id += 1
            self.on_event("unknown_id", f"unknown frame ID 0x{msg.arbitration_id:X} (DLC {msg.dlc}) "
                                        f"at t={msg.timestamp:.6f}")

    def poll(self, now: float) -> list[Sample]:
        """Close an open tick if no frame has arrived for idle_close_s (now: same clock as timestamps)."""
        if self._open and now - self._last_rx > self.idle_close:
            return self._close()
        return []

    def flush(self) -> list[Sample]:
        """End of stream: close the open tick, if any."""
        return self._close() if self._open else []

    # ------------------------------------------------------------------------------------------
    def _out_of_range(self, fr: _Frame, fid: int, bad: list[tuple[int, float]]) -> None:
        """Values outside channels.yaml ranges: not used (held), counted, reported."""
        if self._open:
            self._oor = True
        else:
            self._pending_oor = True
        c = self.counters
        for j, v in bad:
            c.out_of_range += 1
            name = self.names[j]
            c.out_of_range_by_channel[name] = c.out_of_range_by_channel.get(name, 0) + 1
            self.on_event("out_of_range", f"{name} = {v:.6g} outside [{self.lo[j]:g}, {self.hi[j]:g}] "
                                          f"({fr.name} 0x{fid:X})")

    def _open_tick(self, raw_time: float, ts: float) -> None:
        if self._last_raw_time is not None and raw_time < self._last_raw_time - 0.5 * _TIME_WRAP_S:
            self._wrap += _TIME_WRAP_S
        t = raw_time + self._wrap
        if self._first_time is None:
            self._first_time = t
        tick = int(round((t - self._first_time) / self.period))
        flags = 0
        if self._last_tick is not None:
            if tick <= self._last_tick:
                self.counters.tick_out_of_order += 1
                self.on_event("tick_out_of_order", f"tick time {t:.6f} s not after the previous tick; ignored")
                self._open = False
                return
            if tick > self._last_tick + 1:
                flags |= FLAG_TICK_GAP
                self.counters.lost_ticks += tick - self._last_tick - 1
                self.on_event("tick_gap", f"{tick - self._last_tick - 1} tick(s) lost before t={t:.6f} s")
        self._last_raw_time = raw_time
        self._open = True
        self._t = t
        self._tick = tick
        self._tick_ts = ts
        self._received = 0
        self._flags = flags
        self._oor = self._pending_oor
        self._pending_oor = False
        self._bits = self._pending_bits
        self._pending_bits = 0

    def _fresh_array(self, bits: int) -> np.ndarray:
        """Bool array of a fresh mask (a copy of a cached one: the Sample may be kept or changed)."""
        a = self._fresh_cache.get(bits)
        if a is None:
            a = np.array([(bits >> j) & 1 for j in range(self._n)], dtype=bool)
            if len(self._fresh_cache) < _FRESH_CACHE_MAX:
                self._fresh_cache[bits] = a
        return a.copy()

    def _close(self) -> list[Sample]:
        self._open = False
        flags = self._flags
        if self._received != self._all_fast:
            flags |= FLAG_MISSING_FRAME
            missing = [f.name for f in self._fast if not self._received & f.bit]
            self.counters.missing_frames += len(missing)
            self.on_event("missing_frame", f"tick t={self._t:.6f} s closed without {', '.join(missing)}")
        if self._oor:
            flags |= FLAG_OUT_OF_RANGE
        self._last_tick = self._tick
        self.counters.samples += 1
        if flags:
            self.counters.flagged_samples += 1
        return [Sample(self._t, self._tick, np.array(self._vals), self._fresh_array(self._bits), flags, self.index)]
