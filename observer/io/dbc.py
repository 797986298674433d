"""DBC databases (cantools) and a fast frame codec, CRC-8 and bus load.

``load_dbc`` parses a DBC with cantools (strict); cantools stays the database and the reference.
``FrameCodec`` is built from a cantools message: for byte-aligned big-endian (Motorola) 8/16/32-bit
signals, which is every fast frame of the thesis layout (ch. 6.3: four 16-bit channels per 8-byte
frame), it packs and unpacks with ``struct`` through straight-line functions generated from the
layout (observer/io/codegen.py; about 0.3 us a frame against 1.6 us for cantools); any other layout
falls back to cantools. Tests check the generated, generic and cantools paths against each other on
every frame and signal (in range, out of range, NaN/SNA) and against hand ``struct`` packing.

Quantisation (what the 2D sensor interface does, 6.5.1): ``raw = round((value - offset) / scale)``,
saturated to the DBC [min, max] range (an ADC saturates; it does not wrap), so
``decode(encode(x))`` is within half a step of ``x`` inside the range. A signal with a ``VAL_``
entry named ``SNA`` encodes NaN as that raw value and decodes it back to NaN; a NaN for a signal
without SNA is an error.

Bus load: worst-case frame length with bit stuffing (Davis, Burns, Bril, Lukkien 2007,
"Controller Area Network schedulability analysis: refuted, revisited and revised", eq. 1)::

    bits = g + 8 n + 13 + floor((g + 8 n - 1) / 4),    g = 34 (11-bit ID) or 54 (29-bit ID)

including the 3-bit inter-frame space; load = sum(bits / cycle_time) / bitrate.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterable, Sequence

import cantools
import numpy as np

from observer.config import repo_root
from observer.io.codegen import compile_function, literal


class DbcError(ValueError):
    """A DBC file cannot be used; str() names the file and the message or signal."""


def logger_dbc_path() -> Path:
    return repo_root() / "can_dbc" / "logger_2d.dbc"


def observer_dbc_path() -> Path:
    return repo_root() / "can_dbc" / "observer.dbc"


def load_dbc(path: str | Path) -> cantools.database.can.Database:
    """Parse a DBC file with cantools (strict: overlapping signals are an error)."""
    path = Path(path)
    try:
        return cantools.database.load_file(str(path), database_format="dbc", strict=True)
    except FileNotFoundError:
        raise DbcError(f"{path}: DBC file not found") from None
    except Exception as exc:  # cantools raises several types; keep the file name in the message
        raise DbcError(f"{path}: cannot parse DBC: {exc}") from None


# ---------------------------------------------------------------------------------------------
_STRUCT_CHARS = {(8, False): "B", (8, True): "b", (16, False): "H", (16, True): "h",
                 (32, False): "I", (32, True): "i"}


@dataclass(frozen=True)
class SignalSpec:
    name: str
    scale: float
    offset: float
    raw_lo: int       # saturation limits in raw digits (DBC [min, max] inside the bit width)
    raw_hi: int
    sna: int | None   # raw value meaning "signal not available" (NaN), from VAL_ "SNA"
    unit: str


class FrameCodec:
    """Encode/decode one CAN message of a DBC, physical values in signal order."""

    def __init__(self, message: cantools.database.can.Message, source: str = ""):
        self.message = message
        self.name: str = message.name
        self.frame_id: int = message.frame_id
        self.is_extended: bool = message.is_extended_frame
        self.length: int = message.length
        self.source = source
        cyc = message.cycle_time
        self.cycle_time_s: float | None = None if not cyc else float(cyc) / 1000.0
        specs = []
        for s in message.signals:
            if s.is_float or s.is_multiplexer or s.multiplexer_ids:
                raise DbcError(f"{source}: message {self.name} signal {s.name}: float or multiplexed "
                               "signals are not used on this bus")
            width_lo = -(1 << (s.length - 1)) if s.is_signed else 0
            width_hi = (1 << (s.length - 1)) - 1 if s.is_signed else (1 << s.length) - 1
            scale, offset = float(s.scale), float(s.offset)
            lo = width_lo if s.minimum is None else max(width_lo, math.ceil((s.minimum - offset) / scale - 1e-9))
            hi = width_hi if s.maximum is None else min(width_hi, math.floor((s.maximum - offset) / scale + 1e-9))
            sna = None
            if s.choices:
                for raw, label in s.choices.items():
                    if str(label) == "SNA":
                        sna = int(raw)
            specs.append(SignalSpec(s.name, scale, offset, lo, hi, sna, s.unit or ""))
        self.signals: tuple[SignalSpec, ...] = tuple(specs)
        self.signal_names: tuple[str, ...] = tuple(s.name for s in specs)
        self._scale = np.array([s.scale for s in specs])
        self._offset = np.array([s.offset for s in specs])
        self._lo = np.array([s.raw_lo for s in specs], dtype=np.int64)
        self._hi = np.array([s.raw_hi for s in specs], dtype=np.int64)
        self._fmt = self._struct_format(message)
        self._struct = struct.Struct(self._fmt) if self._fmt else None
        self.np_dtype = self._numpy_dtype() if self._fmt else None
        # raw digits <-> payload: struct for byte-aligned layouts, generated shifts and masks on the
        # payload as one integer for any other integer layout (e.g. OBS_STATUS's 1- and 4-bit fields)
        if self._struct is not None:
            self._pack, self._unpack = self._struct.pack, self._struct.unpack
        else:
            self._pack, self._unpack = self._compile_bit_layout(message)
        self._scale_t = tuple(float(x) for x in self._scale)
        self._offset_t = tuple(float(x) for x in self._offset)
        self._sna_any = any(s.sna is not None for s in specs)
        # The hot paths: generated straight-line code, generic (cantools) code where no layout compiled.
        compiled = self._pack is not None
        self.decode = self._compile_decode() if compiled else self._decode_generic
        self.encode = self._compile_encode() if compiled else self._encode_generic
        self.encode_mapping = self._compile_encode(from_mapping=True) if compiled else self._encode_mapping_generic

    # -- layout -----------------------------------------------------------------------------
    def _struct_format(self, message) -> str | None:
        """'>HHHH'-like format if every signal is a byte-aligned big-endian 8/16/32-bit field."""
        fields = []
        for s in message.signals:
            char = _STRUCT_CHARS.get((s.length, bool(s.is_signed)))
            if s.byte_order != "big_endian" or char is None or s.start % 8 != 7:
                return None
            fields.append((s.start // 8, s.length // 8, char))
        order = sorted(range(len(fields)), key=lambda i: fields[i][0])
        if order != list(range(len(fields))):
            return None  # keep signal order == byte order so unpack returns signal order
        fmt, pos = ">", 0
        for byte, size, char in fields:
            if byte < pos:
                return None
            fmt += "x" * (byte - pos) + char
            pos = byte + size
        if pos > self.length:
            return None
        return fmt + "x" * (self.length - pos)

    def _compile_bit_layout(self, message):
        """(pack(*raw) -> bytes, unpack(data) -> raw tuple) by shifts and masks, or (None, None).

        The payload as one integer: X = int.from_bytes(data, "big") for big-endian (Motorola)
        signals, whose DBC start bit s is the MSB (byte s // 8, bit s % 8), so the MSB sits
        8 (s // 8) + 7 - s % 8 bits from the left and the field spans length bits to the right of it;
        int.from_bytes(data, "little") for little-endian (Intel) signals, whose start bit is the LSB.
        """
        nbits = 8 * self.length
        fields = []
        for s in message.signals:
            if s.byte_order == "big_endian":
                msb = 8 * (s.start // 8) + 7 - s.start % 8
                shift = nbits - (msb + s.length)
                order = "big"
            else:
                shift, order = s.start, "little"
            if shift < 0 or shift + s.length > nbits:
                return None, None
            fields.append((order, shift, (1 << s.length) - 1, s.length, bool(s.is_signed)))
        orders = sorted({f[0] for f in fields})
        n = len(fields)
        un = ["def unpack(data):"] + [f"    x_{o} = int.from_bytes(data, {o!r})" for o in orders]
        pk = [f"def pack({', '.join(f'r{j}' for j in range(n))}):"]
        parts = {o: [] for o in orders}
        for j, (order, shift, mask, length, signed) in enumerate(fields):
            un.append(f"    r{j} = (x_{order} >> {shift}) & {mask:#x}")
            if signed:
                un.append(f"    if r{j} & {1 << (length - 1):#x}:")
                un.append(f"        r{j} -= {1 << length:#x}")
            parts[order].append(f"((r{j} & {mask:#x}) << {shift})")
        un.append(f"    return ({', '.join(f'r{j}' for j in range(n))},)")
        for o in orders:
            pk.append(f"    x_{o} = {' | '.join(parts[o]) or '0'}")
        if len(orders) == 1:
            pk.append(f"    return x_{orders[0]}.to_bytes({self.length}, {orders[0]!r})")
        else:  # both orders in one frame: OR the two byte images
            pk.append(f"    return (x_big | int.from_bytes(x_little.to_bytes({self.length}, 'little'), 'big'))"
                      f".to_bytes({self.length}, 'big')")
        unpack = compile_function("unpack", "\n".join(un) + "\n", {})
        pack = compile_function("pack", "\n".join(pk) + "\n", {})
        return pack, unpack

    def _numpy_dtype(self) -> np.dtype:
        names, formats, offsets = [], [], []
        pos = 0
        for s, (byte, size) in zip(self.message.signals, self._byte_fields()):
            names.append(s.name)
            formats.append((">i" if s.is_signed else ">u") + str(size))
            offsets.append(byte)
        return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": self.length})

    def _byte_fields(self):
        return [(s.start // 8, s.length // 8) for s in self.message.signals]

    @property
    def fast(self) -> bool:
        """True for a byte-aligned struct layout (every logger frame)."""
        return self._struct is not None

    @property
    def compiled(self) -> bool:
        """True when encode/decode are generated code (struct or bit layout), not cantools."""
        return self._pack is not None

    @property
    def resolution(self) -> np.ndarray:
        """Quantisation step of each signal (physical units)."""
        return self._scale.copy()

    # -- quantisation -----------------------------------------------------------------------
    def quantise(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Physical values (..., n_signals) -> (raw int64 digits, saturated bool mask).

        NaN becomes the SNA raw value where the signal has one; otherwise ValueError.
        """
        v = np.asarray(values, dtype=np.float64)
        nan = np.isnan(v)
        raw_f = np.round((np.where(nan, 0.0, v) - self._offset) / self._scale)
        sat = (raw_f < self._lo) | (raw_f > self._hi)
        raw = np.clip(raw_f, self._lo, self._hi).astype(np.int64)
        if nan.any():
            sna = np.array([s.sna if s.sna is not None else 0 for s in self.signals], dtype=np.int64)
            has = np.array([s.sna is not None for s in self.signals])
            bad = nan & ~has
            if bad.any():
                j = int(np.argwhere(bad)[0][-1])
                raise ValueError(f"{self.name}.{self.signal_names[j]}: NaN cannot be encoded "
                                 "(signal has no SNA value)")
            raw = np.where(nan, sna, raw)
            sat = sat & ~nan
        return raw, sat

    # -- generated fast paths (struct layouts) -----------------------------------------------
    def decode_source(self) -> tuple[str, list[str], dict]:
        """Generated-code pieces of decode: (unpack line into r0..rn-1, one physical-value
        expression per signal, the globals they need). Also used by the tick assembler."""
        n = len(self.signals)
        terms = []
        for j, spec in enumerate(self.signals):
            term = f"r{j} * {literal(spec.scale)} + {literal(spec.offset)}"
            if spec.sna is not None:
                term = f"(_nan if r{j} == {literal(spec.sna)} else {term})"
            terms.append(term)
        unpack = f"{', '.join(f'r{j}' for j in range(n))}, = _unpack(data)"
        return unpack, terms, {"_unpack": self._unpack, "_nan": math.nan}

    def _compile_decode(self) -> Callable[[bytes], list[float]]:
        """decode(data): unpack raw digits, then raw * scale + offset per signal (SNA -> NaN)."""
        unpack, terms, namespace = self.decode_source()
        src = f"def decode(data):\n    {unpack}\n    return [{', '.join(terms)}]\n"
        fn = compile_function("decode", src, namespace)
        fn.__doc__ = f"{self.name}: payload -> physical values in signal order (generated)."
        return fn

    def _compile_encode(self, from_mapping: bool = False) -> Callable:
        """encode(values) / encode_mapping(mapping) for a struct layout: quantise, saturate, NaN -> SNA.

        encode_mapping reads each signal by name and, like the daemon, treats a value that is not a
        finite number (None, a string, +-inf) as NaN.
        """
        lines = ["def encode(m):"] if from_mapping else ["def encode(values):"]
        n = len(self.signals)
        if not from_mapping:
            lines.append(f"    {', '.join(f'v{j}' for j in range(n))}, = values")
        for j, spec in enumerate(self.signals):
            v, r = f"v{j}", f"r{j}"
            if from_mapping:
                lines.append(f"    {v} = m[{spec.name!r}]")
                lines.append(f"    if {v}.__class__ is not float:")
                lines.append(f"        {v} = _as_float({v})")
                lines.append(f"    if -_inf < {v} < _inf:")
            else:
                lines.append(f"    if {v} == {v}:")
            lines.append(f"        {r} = round(({v} - {literal(spec.offset)}) / {literal(spec.scale)})")
            lines.append(f"        if {r} < {literal(spec.raw_lo)}:")
            lines.append(f"            {r} = {literal(spec.raw_lo)}")
            lines.append(f"        elif {r} > {literal(spec.raw_hi)}:")
            lines.append(f"            {r} = {literal(spec.raw_hi)}")
            lines.append("    else:")
            if spec.sna is not None:
                lines.append(f"        {r} = {literal(spec.sna)}")
            else:
                lines.append(f"        raise ValueError({self.name + '.' + spec.name + ': NaN cannot be encoded (signal has no SNA value)'!r})")
        lines.append(f"    return _pack({', '.join(f'r{j}' for j in range(n))})")
        fn = compile_function("encode", "\n".join(lines) + "\n",
                              {"_pack": self._pack, "_as_float": as_float, "_inf": math.inf})
        fn.__doc__ = (f"{self.name}: {'mapping signal name -> value' if from_mapping else 'values in signal order'}"
                      " -> payload (generated).")
        return fn

    # -- single frame (generic) -------------------------------------------------------------
    def _encode_generic(self, values: Sequence[float]) -> bytes:
        """Physical values in signal order -> payload bytes (quantised, saturated; NaN -> SNA).

        ``encode`` is this where no layout compiled; otherwise generated code doing the same
        arithmetic (this generic path, packing by struct or cantools, is the tests' reference).
        """
        raw = []
        for v, spec in zip(values, self.signals):
            if v != v:  # NaN
                if spec.sna is None:
                    raise ValueError(f"{self.name}.{spec.name}: NaN cannot be encoded (signal has no SNA value)")
                raw.append(spec.sna)
                continue
            r = round((v - spec.offset) / spec.scale)
            raw.append(spec.raw_lo if r < spec.raw_lo else spec.raw_hi if r > spec.raw_hi else r)
        return self._pack_generic(raw)

    def pack_raw(self, raw: Sequence[int]) -> bytes:
        """Raw digits in signal order -> payload."""
        if self._pack is not None:
            return self._pack(*raw)
        return self._pack_generic(raw)

    def _pack_generic(self, raw: Sequence[int]) -> bytes:
        if self._struct is not None:
            return self._struct.pack(*raw)
        data = dict(zip(self.signal_names, (int(r) for r in raw)))
        return bytes(self.message.encode(data, scaling=False, strict=False))

    def encode_dict(self, values: dict[str, float]) -> bytes:
        return self.encode([values[n] for n in self.signal_names])

    def _encode_mapping_generic(self, m) -> bytes:
        """Mapping signal name -> value; anything not a finite number (None, +-inf, text) counts as NaN."""
        return self._encode_generic([as_float(m[n]) for n in self.signal_names])

    def _decode_generic(self, data: bytes) -> list[float]:
        """Payload -> physical values in signal order (SNA -> NaN). len(data) must equal the DLC.

        ``decode`` is this where no layout compiled; otherwise generated code doing the same
        arithmetic (this generic path, unpacking by struct or cantools, is the tests' reference).
        """
        if self._struct is not None:
            raw = self._struct.unpack(data)
        else:
            d = self.message.decode(data, decode_choices=False, scaling=False)
            raw = [int(d[n]) for n in self.signal_names]
        out = [r * s + o for r, s, o in zip(raw, self._scale_t, self._offset_t)]
        if self._sna_any:
            for j, spec in enumerate(self.signals):
                if spec.sna is not None and raw[j] == spec.sna:
                    out[j] = math.nan
        return out

    # -- many frames (replay) ---------------------------------------------------------------
    def pack_many(self, raw: np.ndarray) -> bytes:
        """(n, n_signals) raw digits -> n payloads concatenated (n * length bytes)."""
        raw = np.asarray(raw)
        if self.np_dtype is not None:
            arr = np.zeros(raw.shape[0], dtype=self.np_dtype)
            for j, name in enumerate(self.signal_names):
                arr[name] = raw[:, j]
            return arr.tobytes()
        return b"".join(self.pack_raw(row) for row in raw)


def as_float(value) -> float:
    """A float for an output value; NaN for anything not a finite number (sent as SNA on CAN)."""
    try:
        f = float(value)
    except (TypeError, ValueError):
        return math.nan
    return f if math.isfinite(f) else math.nan


class DbcCodec:
    """All messages of one DBC, by frame ID and by name."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.db = load_dbc(self.path)
        self.codecs: tuple[FrameCodec, ...] = tuple(FrameCodec(m, str(self.path)) for m in self.db.messages)
        self.by_id: dict[int, FrameCodec] = {c.frame_id: c for c in self.codecs}
        self.by_name: dict[str, FrameCodec] = {c.name: c for c in self.codecs}
        self.signal_owner: dict[str, FrameCodec] = {}
        for c in self.codecs:
            for n in c.signal_names:
                self.signal_owner[n] = c

    def __getitem__(self, name: str) -> FrameCodec:
        try:
            return self.by_name[name]
        except KeyError:
            raise DbcError(f"{self.path}: no message named {name!r}") from None


@lru_cache(maxsize=8)
def cached_codec(path: str) -> DbcCodec:
    return DbcCodec(path)


# ---------------------------------------------------------------------------------------------
def crc8_j1850(data: bytes | Iterable[int], init: int = 0xFF, xor_out: int = 0xFF) -> int:
    """CRC-8 SAE J1850: polynomial 0x1D, init 0xFF, final XOR 0xFF, not reflected (check 0x4B)."""
    crc = init
    for byte in data:
        crc = _CRC8_TABLE[crc ^ byte]
    return crc ^ xor_out


def _crc8_table() -> tuple[int, ...]:
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = ((c << 1) ^ 0x1D) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        table.append(c)
    return tuple(table)


_CRC8_TABLE = _crc8_table()


# ---------------------------------------------------------------------------------------------
def frame_bits_worst_case(dlc: int, extended: bool = False) -> int:
    """Worst-case bits on the wire for a data frame incl. stuffing and inter-frame space."""
    g = 54 if extended else 34
    return g + 8 * dlc + 13 + (g + 8 * dlc - 1) // 4


@dataclass(frozen=True)
class MessageLoad:
    name: str
    frame_id: int
    dlc: int
    cycle_time_s: float
    bits: int
    load: float  # fraction of the bitrate


def bus_load(codec: DbcCodec, bitrate: float = 1_000_000.0) -> list[MessageLoad]:
    """Worst-case bus load of every message (each must have a GenMsgCycleTime)."""
    out = []
    for c in codec.codecs:
        if not c.cycle_time_s:
            raise DbcError(f"{codec.path}: message {c.name} has no GenMsgCycleTime attribute")
        bits = frame_bits_worst_case(c.length, c.is_extended)
        out.append(MessageLoad(c.name, c.frame_id, c.length, c.cycle_time_s, bits, bits / c.cycle_time_s / bitrate))
    return out
