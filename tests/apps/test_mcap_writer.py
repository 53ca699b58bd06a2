"""The lean MCAP writer writes what ``mcap.writer.Writer`` writes: same records read back by
``mcap``'s reader (CRCs checked), same summary, chunk and message indexes that find every
message, in several chunks."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from redundancy.apps.report.mcap_log import decode_values, encode_values
from redundancy.apps.report.mcap_writer import LeanWriter


def _write(writer: object, lean: bool) -> None:
    w = writer
    if not lean:
        w.start(profile="ros2", library="redundancy")  # type: ignore[attr-defined]
    w.add_metadata("run", {"robot": "smartpal5"})  # type: ignore[attr-defined]
    schema = w.register_schema("std_msgs/msg/Float64MultiArray", "ros2msg", b"float64[] data")  # type: ignore[attr-defined]
    a = w.register_channel("/A/x", "cdr", schema, {"fields": "x [mm]"})  # type: ignore[attr-defined]
    b = w.register_channel("/B/y", "cdr", schema, {})  # type: ignore[attr-defined]
    w.register_channel("/C/never", "cdr", schema, {})  # type: ignore[attr-defined]
    for k in range(3000):
        stamp = 1_000_000 * k
        values = tuple(float(k + i) for i in range(23))
        if lean and k % 2:
            w.add_values_batch([(a, stamp, values)])  # type: ignore[attr-defined]
        elif lean:
            w.add_values(a, stamp, values)  # type: ignore[attr-defined]
        else:
            w.add_message(a, stamp, encode_values(values), stamp)  # type: ignore[attr-defined]
        if k % 3 == 0:
            w.add_message(b, stamp + 5, b"\x00\x01\x00\x00raw", stamp + 5)  # type: ignore[attr-defined]
    w.finish()  # type: ignore[attr-defined]


def _read(data: bytes) -> tuple[object, list[tuple[str, int, int, bytes]]]:
    reader = make_reader(io.BytesIO(data), validate_crcs=True)
    summary = reader.get_summary()
    messages = [
        (channel.topic, m.log_time, m.publish_time, m.data)
        for _, channel, m in reader.iter_messages(log_time_order=True)
    ]
    return summary, messages


@pytest.mark.parametrize("chunk_size", [1 << 20, 4096])
def test_same_messages_and_summary_as_the_mcap_writer(chunk_size: int) -> None:
    ours, theirs = io.BytesIO(), io.BytesIO()
    _write(LeanWriter(ours, profile="ros2", library="redundancy", chunk_size=chunk_size), True)
    _write(Writer(theirs, chunk_size=chunk_size, compression=CompressionType.ZSTD), False)
    summary, messages = _read(ours.getvalue())
    expected_summary, expected = _read(theirs.getvalue())
    assert messages == expected and len(messages) == 4000
    assert summary is not None and expected_summary is not None
    s, e = summary.statistics, expected_summary.statistics  # type: ignore[attr-defined]
    assert s == e
    assert s.chunk_count == e.chunk_count and (chunk_size > 1 << 19 or s.chunk_count > 10)
    assert summary.channels == expected_summary.channels  # type: ignore[attr-defined]
    assert summary.schemas == expected_summary.schemas  # type: ignore[attr-defined]
    ours_index = summary.chunk_indexes  # type: ignore[attr-defined]
    their_index = expected_summary.chunk_indexes  # type: ignore[attr-defined]
    assert [(c.message_start_time, c.message_end_time) for c in ours_index] == [
        (c.message_start_time, c.message_end_time) for c in their_index
    ]
    assert decode_values(messages[0][3]) == tuple(float(i) for i in range(23))
    reader = make_reader(io.BytesIO(ours.getvalue()))
    assert reader.get_header().profile == "ros2"
    assert [m.name for m in reader.iter_metadata()] == ["run"]
    topics = [c.topic for _, c, _ in reader.iter_messages(topics=["/B/y"])]
    assert topics == ["/B/y"] * 1000  # the message indexes find a channel's messages


def test_a_file_without_messages_reads_back(tmp_path: Path) -> None:
    stream = io.BytesIO()
    writer = LeanWriter(stream, profile="ros2", library="redundancy")
    writer.register_schema("s", "ros2msg", b"")
    writer.finish()
    writer.finish()  # a second call does nothing
    summary, messages = _read(stream.getvalue())
    assert messages == [] and summary is not None
    assert summary.statistics.message_count == 0  # type: ignore[attr-defined]
