"""Data ports over DDS: the writer of a local out-port's topic (:class:`Publication`), the
readers feeding local in-ports through their guards (:class:`Subscription`) and the
:class:`DdsConnector` a connection is (see :mod:`redundancy.rtc.dds.transport`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

from cyclonedds.core import ReadCondition
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader

from redundancy.rtc.dds.entities import ANY_SAMPLE, delete_entity, take_serialized
from redundancy.rtc.dds.messages import ValueCodec
from redundancy.rtc.dds.naming import data_topic
from redundancy.rtc.dds.options import SAMPLE_OVERHEAD_BYTES, history_depth
from redundancy.rtc.ports import ConnectorPolicy, InPort, OutPort

__all__ = ["DdsConnector", "PubSubHost", "Publication", "Subscription"]


class PubSubHost(Protocol):
    """What publications, subscriptions and connectors need of their transport."""

    closed: bool
    _data_type: type[Any]

    @property
    def namespace(self) -> str: ...

    @property
    def timed(self) -> bool: ...

    def _writer(self, topic_name: str, depth: int) -> DataWriter[Any]: ...

    def _reader(self, topic_name: str, depth: int) -> DataReader[Any]: ...

    def _close_connector(
        self,
        connector: DdsConnector,
        publication: Publication | None,
        subscriptions: Sequence[Subscription],
    ) -> None: ...


class Publication:
    """The one writer of a local out-port's topic, shared by the port's connectors."""

    def __init__(
        self, transport: PubSubHost, source: OutPort[Any], codec: ValueCodec, depth: int
    ) -> None:
        self.transport = transport
        self.source = source
        self.codec = codec
        self.topic_name = data_topic(transport.namespace, source.owner, source.name)
        self.depth = depth
        self.writer: DataWriter[Any] = transport._writer(self.topic_name, depth)
        self.connectors: list[DdsConnector] = []
        self.written = 0

    def grow(self, depth: int) -> None:
        """Recreate the writer with a deeper history (only while wiring, before any write)."""
        if depth <= self.depth:
            return
        delete_entity(self.writer)
        self.depth = depth
        self.writer = self.transport._writer(self.topic_name, depth)

    def write(self, value: Any, stamp: float) -> None:
        self.writer.write(self.codec.to_message(value, stamp, self.transport.timed))
        self.written += 1


class Subscription:
    """A reader of an out-port's topic feeding one local in-port."""

    def __init__(
        self, transport: PubSubHost, topic_name: str, target: InPort[Any], codec: ValueCodec
    ) -> None:
        self.topic_name = topic_name
        self.target = target
        self.codec = codec
        self.depth = history_depth(target.policy)
        self.reader: DataReader[Any] = transport._reader(topic_name, self.depth)
        self.data_type = transport._data_type
        self.condition = ReadCondition(self.reader, ANY_SAMPLE)
        self.dropped = 0
        """Samples that could not be decoded into the port's type (refused by the port too)."""

    def deliver(self, now: float) -> int:
        """Hand every sample taken to the in-port (through its guard); how many it accepted."""
        count = 0
        target = self.target
        guard = target.guard  # (a component may guard its ports after they are connected)
        length = guard.max_length if guard is not None else None
        max_bytes = SAMPLE_OVERHEAD_BYTES + 8 * length if length is not None else None
        while True:
            batch, done = take_serialized(self.reader)
            for data in batch:
                if max_bytes is not None and len(data) > max_bytes:
                    target.refuse(
                        f"a sample of {len(data)} bytes on {self.topic_name}: more than "
                        f"{max_bytes} for the {length} values of the port (refused undecoded)",
                        now,
                    )
                    continue
                try:
                    message = self.data_type.deserialize(data)
                    value, stamp = self.codec.from_message(message, now)
                except Exception as error:  # anything a foreign writer sends must not stop us
                    self.dropped += 1
                    target.refuse(
                        f"a sample of {self.topic_name} that is not a {self.codec.type_name}: "
                        f"{type(error).__name__}: {error}",
                        now,
                    )
                    continue
                if target.offer(value, stamp, now):
                    count += 1
            if done:
                return count


class DdsConnector:
    """A connection carried by DDS (see :class:`DdsTransport`); ``topic`` is its topic name."""

    def __init__(
        self,
        source: OutPort[Any],
        targets: Sequence[InPort[Any]],
        policy: ConnectorPolicy | None,
        topic: str,
        publication: Publication | None,
        subscriptions: Sequence[Subscription],
        transport: PubSubHost,
    ) -> None:
        self.source: OutPort[Any] = source
        self.targets: tuple[InPort[Any], ...] = tuple(targets)
        self.policy = policy
        self.topic = topic
        self._publication = publication
        self._subscriptions = list(subscriptions)
        self._transport = transport

    def send(self, value: Any, stamp: float) -> None:
        """Publish ``value`` (once per out-port, whatever the number of its connectors)."""
        publication = self._publication
        if (
            publication is not None
            and publication.connectors[0] is self
            and not self._transport.closed
        ):
            publication.write(value, stamp)

    def close(self) -> None:
        """Stop reading for the local targets; delete the writer with the port's last connector."""
        self._transport._close_connector(self, self._publication, self._subscriptions)
        self._publication = None
        self._subscriptions = []

    def __repr__(self) -> str:
        targets = ", ".join(t.full_name for t in self.targets)
        return f"DdsConnector({self.source.full_name} -> {targets} on {self.topic!r})"
