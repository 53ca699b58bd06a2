"""A foreign participant: plain ``cyclonedds`` writers on a system's topics, in a child process.

Nothing of ``redundancy.rtc.dds`` is used to write: the data type is ROS 2's
``std_msgs/msg/Float64MultiArray`` as ``rosidl`` defines it (:mod:`.ros2_types`), written by a
``cyclonedds.pub.DataWriter`` of its own ``DomainParticipant`` — what any other program on the
domain could do. Requests use the ``RedundancyConfig`` request type (the same topic type), or
raw bytes for payloads no well-typed writer can produce.

:func:`writer_main` runs in a spawned process and obeys commands on a pipe, answering each:

* ``("data", topic, values, count, rate_hz)`` → ``("ok", sent, seconds)``: ``count`` samples of
  ``values`` at ``rate_hz`` (0: as fast as it can);
* ``("big", topic, n, count)`` → ``("ok", count, seconds)``: ``count`` samples of ``n``
  numbers, back to back;
* ``("layout", topic, values, data_offset, label)`` → ``("ok", 1, seconds)``: one sample whose
  layout has that ``data_offset`` and one dimension of that ``label``;
* ``("raw", topic, payload)`` → ``("ok", 1, seconds)``, or ``("refused", code)`` when Cyclone
  DDS refuses to write those bytes (it checks every sample against the type);
* ``("request", service, fields, seq)`` / ``("raw_request", service, payload, seq)`` →
  ``("reply", status, error, id, comment)``, ``("no reply",)`` or ``("refused", code)``: a
  request on
  ``rq/<service>Request``, then the reply with its ``guid`` and ``seq`` on
  ``rr/<service>Reply``; ``("raw_request_only", service, payload)`` → ``("ok",)`` without
  waiting for a reply.
"""

from __future__ import annotations

import time
from typing import Any

from .helpers import LINGER_S, LOADED_S

GUID = 0x0F0E1C4
"""The foreign client's ``guid``."""


def _qos(durable: bool) -> Any:
    from cyclonedds.core import Policy
    from cyclonedds.qos import Qos
    from cyclonedds.util import duration

    return Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(seconds=1)),
        Policy.Durability.TransientLocal if durable else Policy.Durability.Volatile,
        Policy.History.KeepLast(1 if durable else 16),
    )


class _Foreigner:
    def __init__(self, domain: int) -> None:
        from cyclonedds.domain import DomainParticipant

        self.participant = DomainParticipant(domain)
        self.writers: dict[str, Any] = {}
        self.clients: dict[str, tuple[Any, Any]] = {}

    def _matched(self, writer: Any) -> None:
        deadline = time.monotonic() + LOADED_S
        while writer.get_publication_matched_status().current_count < 1:
            if time.monotonic() > deadline:
                raise TimeoutError(f"no reader matched {writer.topic.name!r}")
            time.sleep(0.002)

    def data_writer(self, name: str) -> Any:
        """A ROS 2-style latched publisher (reliable, transient local, keep last 1): what the
        in-ports' readers match."""
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic

        from .ros2_types import RosFloat64MultiArray

        writer = self.writers.get(name)
        if writer is None:
            topic = Topic(self.participant, name, RosFloat64MultiArray)
            writer = self.writers[name] = DataWriter(self.participant, topic, _qos(True))
            self._matched(writer)
        return writer

    def client(self, service: str) -> tuple[Any, Any]:
        from cyclonedds.pub import DataWriter
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic

        from redundancy.components.config_codec import (
            RedundancyConfigReply,
            RedundancyConfigRequest,
        )

        if service not in self.clients:
            p = self.participant
            request = Topic(p, f"rq/{service}Request", RedundancyConfigRequest)
            reply = Topic(p, f"rr/{service}Reply", RedundancyConfigReply)
            writer = DataWriter(p, request, _qos(False))
            reader = DataReader(p, reply, _qos(False))
            self._matched(writer)
            self.clients[service] = (writer, reader)
        return self.clients[service]

    def write_data(self, name: str, values: list[float], count: int, rate_hz: float) -> Any:
        from .ros2_types import RosFloat64MultiArray

        writer = self.data_writer(name)
        sample = RosFloat64MultiArray(data=values)
        started = time.perf_counter()
        for k in range(count):
            if rate_hz > 0:
                wait = started + k / rate_hz - time.perf_counter()
                if wait > 0:
                    time.sleep(wait)
            writer.write(sample)
        return ("ok", count, time.perf_counter() - started)

    def write_layout(self, name: str, values: list[float], offset: int, label: str) -> Any:
        from .ros2_types import RosFloat64MultiArray, RosMultiArrayDimension, RosMultiArrayLayout

        dim = RosMultiArrayDimension(label, len(values), len(values))
        sample = RosFloat64MultiArray(RosMultiArrayLayout([dim], offset), values)
        started = time.perf_counter()
        self.data_writer(name).write(sample)
        return ("ok", 1, time.perf_counter() - started)

    def write_raw(self, writer: Any, payload: bytes) -> int:
        """Write serialized bytes as they are; Cyclone DDS's return code (< 0: refused)."""
        from cyclonedds._clayer import ddspy_write

        return int(ddspy_write(writer._ref, payload))

    def call(self, service: str, payload: bytes, seq: int) -> Any:
        from redundancy.components.config_codec import RedundancyConfigReply

        writer, reader = self.client(service)
        code = self.write_raw(writer, payload)
        if code < 0:
            return ("refused", code)
        deadline = time.monotonic() + LOADED_S
        while time.monotonic() < deadline:
            for data, info in _take(reader):
                if not info.valid_data:
                    continue
                reply = RedundancyConfigReply.deserialize(data)
                if reply.guid == GUID and reply.seq == seq:
                    result = reply.result
                    return ("reply", reply.status, reply.error, result.id, result.comment)
            time.sleep(0.002)
        return ("no reply",)

    def close(self) -> None:
        for entity in [*self.writers.values(), *(e for c in self.clients.values() for e in c)]:
            entity.__del__()
        self.participant.__del__()


def _take(reader: Any) -> list[tuple[bytes, Any]]:
    from cyclonedds._clayer import ddspy_take
    from cyclonedds.core import InstanceState, SampleState, ViewState

    taken = ddspy_take(reader._ref, SampleState.Any | ViewState.Any | InstanceState.Any, 64)
    return [] if isinstance(taken, int) else list(taken)


def request_bytes(fields: dict[str, Any], seq: int) -> bytes:
    """A serialized ``RedundancyConfig`` request with these fields (``guid`` :data:`GUID`)."""
    from redundancy.components.config_codec import RedundancyConfigRequest

    return bytes(RedundancyConfigRequest(guid=GUID, seq=seq, **fields).serialize())


def writer_main(domain: int, conn: Any, ready: Any, stop: Any) -> None:
    """Obey the commands of the module's documentation until ``stop`` (or ``LINGER_S`` after
    the last command)."""
    foreigner = _Foreigner(domain)
    try:
        ready.set()
        deadline = time.monotonic() + LINGER_S
        while not stop.is_set() and time.monotonic() < deadline:
            if not conn.poll(0.05):
                continue
            command = conn.recv()
            deadline = time.monotonic() + LINGER_S
            try:
                conn.send(_obey(foreigner, command))
            except Exception as error:
                conn.send(("error", f"{type(error).__name__}: {error}"))
    finally:
        foreigner.close()


def _obey(foreigner: _Foreigner, command: tuple[Any, ...]) -> Any:
    kind = command[0]
    if kind == "data":
        _, topic, values, count, rate_hz = command
        return foreigner.write_data(topic, values, count, rate_hz)
    if kind == "big":
        _, topic, n, count = command
        return foreigner.write_data(topic, [0.5] * n, count, 0.0)
    if kind == "layout":
        _, topic, values, offset, label = command
        return foreigner.write_layout(topic, values, offset, label)
    if kind == "raw":
        _, topic, payload = command
        started = time.perf_counter()
        code = foreigner.write_raw(foreigner.data_writer(topic), payload)
        return ("refused", code) if code < 0 else ("ok", 1, time.perf_counter() - started)
    if kind == "request":
        _, service, fields, seq = command
        return foreigner.call(service, request_bytes(fields, seq), seq)
    if kind == "raw_request":
        _, service, payload, seq = command
        return foreigner.call(service, payload, seq)
    if kind == "raw_request_only":  # no reply expected
        _, service, payload = command
        code = foreigner.write_raw(foreigner.client(service)[0], payload)
        return ("refused", code) if code < 0 else ("ok",)
    raise ValueError(f"unknown command {kind!r}")
