"""A lean MCAP writer: the file ``mcap.writer.Writer`` writes, at a fraction of its cost per
message.

The run log writes some fifteen messages every 1 ms cycle. ``mcap.writer.Writer`` builds a
``Message`` record object per message, writes it field by field through a seekable buffer and
keeps its statistics and indexes in Python objects: about as much time per cycle as the
components' own plumbing (``docs/benchmarks.md``, issue 13). :class:`LeanWriter` writes the
same records — magic, header, schemas and channels in the first chunk, metadata, zstd chunks
with their uncompressed CRC, one message index per channel and chunk, data end, and the summary:
schemas, channels, statistics, chunk indexes, metadata indexes, summary offsets, the footer with
its CRC — but packs a message record (and, for a port value, its CDR payload) with one
``struct.pack`` into the open chunk, and its index entry into a flat ``array`` (no object per
message for the garbage collector to track until the chunk is written). Every record but the
message is encoded by the ``mcap`` package's own record classes.

Times are nanoseconds (``log_time``, ``publish_time``), as in MCAP.
"""

from __future__ import annotations

import struct
import zlib
from array import array
from typing import IO

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

__all__ = ["MAGIC", "LeanWriter"]

MAGIC = struct.pack("<8B", 137, 77, 67, 65, 80, 48, 13, 10)
"""The MCAP magic bytes that open and close a file."""
_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log, publish
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
_CDR_HEADER = b"\x00\x01\x00\x00"  # CDR, little endian
_OP_MESSAGE = int(Opcode.MESSAGE)


def _records(*records: object) -> bytes:
    builder = RecordBuilder()
    for record in records:
        record.write(builder)  # type: ignore[attr-defined]
    return bytes(builder.end())  # type: ignore[no-untyped-call]


class LeanWriter:
    """Writes one MCAP file to ``stream`` (binary, positioned at its start).

    Args:
        stream: the output; :meth:`finish` does not close it.
        profile: the header's profile (``"ros2"`` for a rosbag2 file).
        library: the header's library.
        chunk_size: a chunk is compressed and written once it holds more bytes than this.
    """

    def __init__(
        self, stream: IO[bytes], *, profile: str, library: str, chunk_size: int = 1 << 20
    ) -> None:
        self._stream = stream
        self._chunk_size = chunk_size
        self._chunk = bytearray()
        self._indexes: dict[int, array[int]] = {}  # per channel: log time, offset, …
        self._chunk_messages = 0
        self._chunk_start = 0
        self._chunk_end = 0
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._messages = 0
        self._start = 0
        self._end = 0
        self._chunks = 0
        self._metadata = 0
        self._packers: dict[int, struct.Struct] = {}
        self._finished = False
        stream.write(MAGIC)
        stream.write(_records(Header(profile=profile, library=library)))

    # ------------------------------------------------------------------ declarations
    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """A new schema (written into the open chunk, as ``mcap`` does); its id (from 1)."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._chunk += _records(schema)
        return schema.id

    def register_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]
    ) -> int:
        """A new channel (written into the open chunk); its id (from 1)."""
        channel = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata=dict(metadata),
        )
        self._channels.append(channel)
        self._counts[channel.id] = 0
        self._chunk += _records(channel)
        return channel.id

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record (between chunks, indexed in the summary)."""
        offset = self._stream.tell()
        record = _records(Metadata(name=name, metadata=dict(data)))
        self._stream.write(record)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=len(record), name=name))
        self._metadata += 1

    # ------------------------------------------------------------------ messages
    def _index(self, channel_id: int, log_time: int, offset: int) -> None:
        index = self._indexes.get(channel_id)
        if index is None:
            index = self._indexes[channel_id] = array("Q")
        index.append(log_time)
        index.append(offset)
        self._counts[channel_id] += 1
        if self._chunk_messages == 0:
            self._chunk_start = self._chunk_end = log_time
        elif log_time < self._chunk_start:
            self._chunk_start = log_time
        elif log_time > self._chunk_end:
            self._chunk_end = log_time
        self._chunk_messages += 1
        if len(self._chunk) > self._chunk_size:
            self._finish_chunk()

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int) -> None:
        """One message of ``data`` (already encoded) on ``channel_id``."""
        offset = len(self._chunk)
        self._chunk += _MESSAGE.pack(
            Opcode.MESSAGE, _MESSAGE_FIELDS + len(data), channel_id, 0, log_time, publish_time
        )
        self._chunk += data
        self._index(channel_id, log_time, offset)

    def add_values(self, channel_id: int, stamp: int, values: tuple[float, ...]) -> None:
        """One ``std_msgs/msg/Float64MultiArray`` with an empty layout and ``values`` (CDR, as
        :func:`~redundancy.apps.report.mcap_log.encode_values`), logged and published at
        ``stamp`` [ns]: record and payload in one ``struct.pack``."""
        n = len(values)
        packer = self._packers.get(n)
        if packer is None:
            packer = self._packers[n] = struct.Struct(f"<BQHIQQ4sIII4x{n}d")
        offset = len(self._chunk)
        self._chunk += packer.pack(
            Opcode.MESSAGE,
            _MESSAGE_FIELDS + 20 + 8 * n,
            channel_id,
            0,
            stamp,
            stamp,
            _CDR_HEADER,
            0,
            0,
            n,
            *values,
        )
        self._index(channel_id, stamp, offset)

    def add_values_batch(self, items: list[tuple[int, int, tuple[float, ...]]]) -> None:
        """:meth:`add_values` for every ``(channel_id, stamp [ns], values)`` of ``items``, in
        order (one cycle of the run log: one call instead of one per port)."""
        chunk, packers, indexes, counts = self._chunk, self._packers, self._indexes, self._counts
        start, end = self._chunk_start, self._chunk_end
        if self._chunk_messages == 0 and items:
            start = end = items[0][1]
        for channel_id, stamp, values in items:
            n = len(values)
            packer = packers.get(n)
            if packer is None:
                packer = packers[n] = struct.Struct(f"<BQHIQQ4sIII4x{n}d")
            offset = len(chunk)
            chunk += packer.pack(
                _OP_MESSAGE, 42 + 8 * n, channel_id, 0, stamp, stamp, _CDR_HEADER, 0, 0, n,
                *values,
            )  # fmt: skip
            index = indexes.get(channel_id)
            if index is None:
                index = indexes[channel_id] = array("Q")
            index.append(stamp)  # flat numbers, no tuple per message: nothing for the
            index.append(offset)  # garbage collector to track until the chunk is written
            counts[channel_id] += 1
            if stamp < start:
                start = stamp
            elif stamp > end:
                end = stamp
        self._chunk_start, self._chunk_end = start, end
        self._chunk_messages += len(items)
        if len(chunk) > self._chunk_size:
            self._finish_chunk()

    def _finish_chunk(self) -> None:
        """Compress and write the open chunk and its message indexes (nothing without
        messages: schemas and channels then wait for the next chunk)."""
        if self._chunk_messages == 0:
            return
        data = bytes(self._chunk)
        compressed = zstandard.compress(data)
        chunk = Chunk(
            message_start_time=self._chunk_start,
            message_end_time=self._chunk_end,
            uncompressed_size=len(data),
            uncompressed_crc=zlib.crc32(data),
            compression="zstd",
            data=compressed,
        )
        start = self._stream.tell()
        record = _records(chunk)
        self._stream.write(record)
        offsets: dict[int, int] = {}
        position = start + len(record)
        indexes = bytearray()
        for channel_id, entries in self._indexes.items():
            offsets[channel_id] = position + len(indexes)
            pairs = list(zip(entries[0::2], entries[1::2], strict=True))
            indexes += _records(MessageIndex(channel_id=channel_id, records=pairs))
        self._stream.write(indexes)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=chunk.message_start_time,
                message_end_time=chunk.message_end_time,
                chunk_start_offset=start,
                chunk_length=len(record),
                message_index_offsets=offsets,
                message_index_length=len(indexes),
                compression=chunk.compression,
                compressed_size=len(compressed),
                uncompressed_size=chunk.uncompressed_size,
            )
        )
        if self._chunks == 0 or chunk.message_start_time < self._start:
            self._start = chunk.message_start_time
        self._end = max(self._end, chunk.message_end_time)
        self._messages += self._chunk_messages
        self._chunks += 1
        self._chunk = bytearray()
        self._indexes = {}
        self._chunk_messages = 0

    @property
    def message_count(self) -> int:
        """Messages added so far."""
        return self._messages + self._chunk_messages

    # ------------------------------------------------------------------ the end
    def finish(self) -> None:
        """The last chunk, data end, the summary and the footer (further calls do nothing)."""
        if self._finished:
            return
        self._finished = True
        self._finish_chunk()
        self._stream.write(_records(DataEnd(data_section_crc=0)))
        summary_start = self._stream.tell()
        statistics = Statistics(
            message_count=self._messages,
            schema_count=len(self._schemas),
            channel_count=len(self._channels),
            attachment_count=0,
            metadata_count=self._metadata,
            chunk_count=self._chunks,
            message_start_time=self._start,
            message_end_time=self._end,
            channel_message_counts={k: n for k, n in self._counts.items() if n},
        )
        groups: list[tuple[Opcode, list[object]]] = [
            (Opcode.SCHEMA, list(self._schemas)),
            (Opcode.CHANNEL, list(self._channels)),
            (Opcode.STATISTICS, [statistics]),
            (Opcode.CHUNK_INDEX, list(self._chunk_indexes)),
            (Opcode.ATTACHMENT_INDEX, []),
            (Opcode.METADATA_INDEX, list(self._metadata_indexes)),
        ]
        summary = bytearray()
        offsets: list[SummaryOffset] = []
        for opcode, records in groups:
            group_start = len(summary)
            summary += _records(*records)
            offsets.append(
                SummaryOffset(
                    group_opcode=opcode,
                    group_start=summary_start + group_start,
                    group_length=len(summary) - group_start,
                )
            )
        summary_offset_start = summary_start + len(summary)
        summary += _records(*offsets)
        footer_head = struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start,
                                  summary_offset_start)  # fmt: skip
        crc = zlib.crc32(footer_head, zlib.crc32(summary))
        self._stream.write(summary)
        self._stream.write(
            _records(
                Footer(
                    summary_start=summary_start,
                    summary_offset_start=summary_offset_start,
                    summary_crc=crc,
                )
            )
        )
        self._stream.write(MAGIC)
