"""A lean chunked MCAP writer: the mcap library's ``Writer`` file layout with a cheap message path.

Why: ``mcap.writer.Writer.add_message`` builds a ``Message`` dataclass and writes it field by field
through a ``BytesIO`` with seeks (about 6-8 us a message here); the daemon logs three or four
messages per 800 Hz tick. Here a message is one ``struct`` pack appended to a ``bytearray`` chunk
(about 1 us). Everything else (header, schema and channel records, chunks, message indexes,
statistics, summary, summary offsets, footer, CRCs) is written with the mcap library's own record
classes in the same order and with the same options as ``Writer(chunk_size, compression)`` with
its defaults (all indexes, repeated schemas and channels, statistics, summary offsets, summary CRC,
no data-section CRC), so the file is byte for byte the one the library writes for the same calls
(tests/foundation/test_mcap.py checks this for every compression).

MCAP record framing (https://mcap.dev/spec): ``opcode u8, length u64, body``, little endian. A
Message body is ``channel_id u16, sequence u32, log_time u64, publish_time u64, data``.
"""
from __future__ import annotations

import struct
import zlib
from typing import IO, Any

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Schema, Statistics,
                          SummaryOffset)
from mcap.writer import MCAP0_MAGIC

_MESSAGE_HEAD = struct.Struct("<BQHIQQ")      # record opcode + length, then the Message fields
_MESSAGE_FIXED = 2 + 4 + 8 + 8                # Message body bytes before the data
_NO_TIME = 1 << 64                            # chunk start time before its first message
COMPRESSIONS = ("zstd", "lz4", "none")


def _compressor(name: str, zstd_level: int = 3):
    if name == "zstd":
        import zstandard
        # level 3 = zstandard.compress, what mcap.writer uses; level 1 is about 1.6x faster on
        # this JSON at a similar ratio
        return zstandard.ZstdCompressor(level=zstd_level).compress, "zstd"
    if name == "lz4":
        import lz4.frame
        return lz4.frame.compress, "lz4"
    if name == "none":
        return None, ""
    raise ValueError(f"MCAP compression must be one of {', '.join(COMPRESSIONS)}, got {name!r}")


def _message_index(channel_id: int, records: list[tuple[int, int]]) -> bytes:
    """MessageIndex record: channel_id u16, records length u32, (log_time u64, offset u64) pairs."""
    n = len(records)
    flat = [x for r in records for x in r]
    return struct.pack(f"<BQHI{2 * n}Q", Opcode.MESSAGE_INDEX, 6 + 16 * n, channel_id, 16 * n, *flat)


class ChunkedMcapWriter:
    """Write an MCAP file: ``start``, ``register_schema``/``register_channel``, ``add_message``
    per message, ``flush`` to close the open chunk, ``finish`` for the summary and footer.

    The stream must be a binary file object with ``write``, ``tell`` and ``flush``. With the
    default zstd level 3 the bytes equal ``mcap.writer.Writer``'s.
    """

    def __init__(self, stream: IO[Any], *, chunk_size: int = 1024 * 1024, compression: str = "zstd",
                 zstd_level: int = 3):
        self._stream = stream
        self._chunk_size = chunk_size
        self._compress, self._compression = _compressor(compression, zstd_level)
        self._chunk = bytearray()                  # uncompressed records of the open chunk
        self._chunk_index: dict[int, list[tuple[int, int]]] = {}  # channel -> [(log_time, offset)]
        self._chunk_start = _NO_TIME
        self._chunk_end = 0
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._chunk_indexes: list[ChunkIndex] = []
        # statistics of the finished chunks (the open chunk is added when it is finished)
        self._channel_counts: dict[int, int] = {}
        self._written_messages = 0
        self._start_time = _NO_TIME
        self._end_time = 0

    # -- set-up -------------------------------------------------------------------------------
    def start(self, profile: str = "", library: str = "") -> None:
        self._stream.write(MCAP0_MAGIC)
        self._write_records(Header(profile, library))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema_id = len(self._schemas) + 1
        schema = Schema(id=schema_id, data=data, encoding=encoding, name=name)
        self._schemas[schema_id] = schema
        self._add_to_chunk(schema)
        return schema_id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        channel_id = len(self._channels) + 1
        channel = Channel(id=channel_id, topic=topic, message_encoding=message_encoding, schema_id=schema_id,
                          metadata=dict(metadata or {}))
        self._channels[channel_id] = channel
        self._add_to_chunk(channel)
        return channel_id

    def _add_to_chunk(self, record) -> None:
        rb = RecordBuilder()
        record.write(rb)
        self._chunk += rb.end()
        if len(self._chunk) > self._chunk_size:
            self._finalize_chunk()

    @property
    def message_count(self) -> int:
        return self._written_messages + sum(len(r) for r in self._chunk_index.values())

    # -- hot path -----------------------------------------------------------------------------
    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        """Append one message to the open chunk (closing it when it exceeds chunk_size).

        Statistics (counts, file start/end time) are gathered per chunk when it is finished.
        """
        chunk = self._chunk
        index = self._chunk_index.get(channel_id)
        if index is None:
            index = self._chunk_index[channel_id] = []
        index.append((log_time, len(chunk)))
        chunk += _MESSAGE_HEAD.pack(Opcode.MESSAGE, _MESSAGE_FIXED + len(data), channel_id, sequence, log_time,
                                    publish_time)
        chunk += data
        if log_time < self._chunk_start:
            self._chunk_start = log_time
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        if len(chunk) > self._chunk_size:
            self._finalize_chunk()

    # -- chunks -------------------------------------------------------------------------------
    def _write_records(self, *records) -> None:
        rb = RecordBuilder()
        for r in records:
            r.write(rb)
        self._stream.write(rb.end())

    def _finalize_chunk(self) -> None:
        if not self._chunk_index:
            return                      # no message yet: schema/channel records wait for one
        counts = self._channel_counts
        for channel_id, records in self._chunk_index.items():
            counts[channel_id] = counts.get(channel_id, 0) + len(records)
            self._written_messages += len(records)
        self._start_time = min(self._start_time, self._chunk_start)
        self._end_time = max(self._end_time, self._chunk_end)
        data = bytes(self._chunk)
        compressed = self._compress(data) if self._compress is not None else data
        chunk = Chunk(compression=self._compression, data=compressed, message_start_time=self._chunk_start,
                      message_end_time=self._chunk_end, uncompressed_crc=zlib.crc32(data),
                      uncompressed_size=len(data))
        start = self._stream.tell()
        rb = RecordBuilder()
        chunk.write(rb)
        chunk_length = rb.count
        self._stream.write(rb.end())
        index_start = self._stream.tell()
        offsets: dict[int, int] = {}
        pos = index_start
        parts = []
        for channel_id, records in self._chunk_index.items():
            offsets[channel_id] = pos
            parts.append(_message_index(channel_id, records))
            pos += len(parts[-1])
        index_length = pos - index_start
        self._stream.write(b"".join(parts))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=chunk.message_start_time, message_end_time=chunk.message_end_time,
            chunk_start_offset=start, chunk_length=chunk_length, message_index_offsets=offsets,
            message_index_length=index_length, compression=chunk.compression, compressed_size=len(compressed),
            uncompressed_size=chunk.uncompressed_size))
        self._chunk = bytearray()
        self._chunk_index = {}
        self._chunk_start = _NO_TIME
        self._chunk_end = 0

    def flush(self) -> None:
        """Close the open chunk (if it has messages) and flush the stream (no fsync)."""
        self._finalize_chunk()
        self._stream.flush()

    def finish(self) -> None:
        """Close the open chunk; write data end, summary, summary offsets, footer and magic."""
        self._finalize_chunk()
        self._write_records(DataEnd(0))
        summary_start = self._stream.tell()
        rb = RecordBuilder()
        offsets: list[SummaryOffset] = []

        def group(opcode: Opcode, records) -> None:
            begin = rb.count
            for r in records:
                r.write(rb)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin,
                                         group_length=rb.count - begin))

        stats = Statistics(attachment_count=0, channel_count=len(self._channels),
                           channel_message_counts=dict(self._channel_counts), chunk_count=len(self._chunk_indexes),
                           message_count=self._written_messages, metadata_count=0,
                           message_start_time=0 if self._start_time == _NO_TIME else self._start_time,
                           message_end_time=self._end_time, schema_count=len(self._schemas))
        group(Opcode.SCHEMA, self._schemas.values())
        group(Opcode.CHANNEL, self._channels.values())
        group(Opcode.STATISTICS, (stats,))
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.ATTACHMENT_INDEX, ())
        group(Opcode.METADATA_INDEX, ())
        summary_offset_start = summary_start + rb.count
        for o in offsets:
            o.write(rb)
        summary = rb.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start), crc)
        self._stream.write(summary)
        self._write_records(Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
                                   summary_crc=crc))
        self._stream.write(MCAP0_MAGIC)
