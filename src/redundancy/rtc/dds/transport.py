"""The DDS transport: data ports as DDS topics, service ports as request/reply topics.

:class:`DdsTransport` implements :class:`~redundancy.rtc.transport.Transport` over Eclipse
Cyclone DDS. Components do not know it is there: an out-port's ``write`` publishes, an
in-port receives the newest value (or a fifo of them) with the arrival time on the local
clock, a required service port's ``call`` is a request/reply exchange.

**Threads.** Ports and components are not thread-safe, so the transport touches them only
in the thread that *polls* it (the execution thread): :meth:`DdsTransport.poll` takes what
the DDS readers hold, hands it to the in-ports (``InPort.receive(value, stamp, clock.now)``)
and answers the service requests for the provided ports of this process. An execution
context must therefore be *attached* (:meth:`DdsTransport.attach`, or
:func:`redundancy.rtc.dds.execution_context`): it polls after every step, and a real-time
context sleeps in :meth:`DdsTransport.sleep`, which answers service requests the moment they
arrive and polls once more just before the next step. A provider's operation thus never runs
while one of its process's components executes.

**Where components live.** ``local`` names the components hosted by this process (``None``:
all of them, one process running a whole system over DDS). The transport writes only for
local out-ports, reads only for local in-ports, serves only local providers and calls only
for local consumers; ports of the other components (built by
:func:`~redundancy.rtc.dds.build_node` from the system file) only give it the topic names.

**QoS.** Data: reliable, ``TRANSIENT_LOCAL`` durability and ``KEEP_LAST`` history of depth 1
(``newest``) or the fifo length: a reader that joins late receives the newest value at once.
Requests: reliable, volatile, keep last 16. Replies: reliable, ``TRANSIENT_LOCAL``, keep last
16 (a reply cannot be lost to a reader not yet matched by the provider).

**Foreign writers.** Any participant of the domain can write on these topics, so nothing it
sends may stop a component or cost it its period. Samples are taken as their CDR bytes and
decoded one by one: a data sample larger than its in-port's guard allows (``max_length``
numbers, :mod:`redundancy.rtc.guard`) is refused by its size, undecoded; one that does not
decode, or that the guard refuses, too (:meth:`InPort.offer`) — the port keeps its last good
value and counts the refusal. A request larger than :data:`MAX_REQUEST_BYTES`, or one that
does not decode or names no operation of the interface, gets an error reply (when its header
can be read) and the provider goes on serving; a reply that does not decode is ignored.
"""

from __future__ import annotations

import logging
import math
import os
import secrets
import struct
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

from cyclonedds._clayer import ddspy_take
from cyclonedds.core import (
    DDSException,
    GuardCondition,
    InstanceState,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from redundancy.model.ports import TimedDoubleSeq
from redundancy.rtc.clock import Clock
from redundancy.rtc.dds.config import apply_default_config
from redundancy.rtc.dds.errors import (
    DdsUnavailable,
    MarshalError,
    RemoteServiceError,
    ServiceTimeout,
)
from redundancy.rtc.dds.messages import (
    FLOAT64_MULTI_ARRAY,
    TIMED_FLOAT64_MULTI_ARRAY,
    Float64MultiArray,
    TimedFloat64MultiArray,
    ValueCodec,
    carried_types,
    value_codec,
)
from redundancy.rtc.dds.naming import data_topic, normalize_namespace, reply_topic, request_topic
from redundancy.rtc.dds.services import CallStatus, ServiceCodec, service_codec
from redundancy.rtc.errors import ServiceUnavailable, UnknownOperationError, WiringError
from redundancy.rtc.execution import ExecutionContext
from redundancy.rtc.guard import Refusals
from redundancy.rtc.ports import NEWEST, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.service import ProvidedService, RequiredService, ServiceChannel

__all__ = [
    "DEFAULT_SERVICE_TIMEOUT_S",
    "ENV_DOMAIN",
    "ENV_NAMESPACE",
    "ENV_TIMED",
    "ENV_TIMEOUT",
    "MAX_REQUEST_BYTES",
    "SAMPLE_OVERHEAD_BYTES",
    "DdsConnector",
    "DdsOptions",
    "DdsServiceChannel",
    "DdsTransport",
    "dds_channel",
]

T = TypeVar("T")

logger = logging.getLogger("redundancy.rtc.dds")

DEFAULT_SERVICE_TIMEOUT_S = 1.0
ENV_NAMESPACE = "REDUNDANCY_DDS_NAMESPACE"
ENV_DOMAIN = "REDUNDANCY_DDS_DOMAIN"
ENV_TIMED = "REDUNDANCY_DDS_TIMED"
ENV_TIMEOUT = "REDUNDANCY_DDS_TIMEOUT_S"
MAX_DOMAIN_ID = 232
SERVICE_DEPTH = 16
_TAKE = 64
_ANY = SampleState.Any | ViewState.Any | InstanceState.Any
SAMPLE_OVERHEAD_BYTES = 1024
"""What a data sample may hold besides its numbers [bytes]: the encapsulation header, the
stamp, a layout of a few labelled dimensions. A sample larger than this plus 8 bytes per number
of its in-port's ``max_length`` is refused undecoded."""
MAX_REQUEST_BYTES = 1 << 16
"""The largest service request decoded [bytes] (a ``RedundancyConfig`` request is about 300);
a larger one gets a ``BAD_REQUEST`` reply undecoded."""
_HEADER = struct.Struct("<Qq")
_HEADER_BE = struct.Struct(">Qq")
_TRUE = {"1", "true", "yes", "on"}


def _ns(seconds: float) -> int:
    return max(0, int(seconds * 1e9))


@dataclass(frozen=True)
class DdsOptions:
    """Settings of a :class:`DdsTransport`.

    Attributes:
        namespace: prefix of every topic name (``""``: none; ROS 2 tokens separated by ``/``).
        domain_id: the DDS domain (0–232; ROS 2's ``ROS_DOMAIN_ID``).
        timed: carry data ports as ``TimedFloat64MultiArray`` (with the writer's stamp)
            instead of ROS 2's ``Float64MultiArray`` (without).
        service_timeout_s: how long a service call waits for a provider to be discovered and
            then for its reply, seconds.
    """

    namespace: str = ""
    domain_id: int = 0
    timed: bool = False
    service_timeout_s: float = DEFAULT_SERVICE_TIMEOUT_S

    def __post_init__(self) -> None:
        object.__setattr__(self, "namespace", normalize_namespace(self.namespace))
        domain = self.domain_id
        if isinstance(domain, bool) or not isinstance(domain, int):
            raise ValueError(f"domain_id must be an integer, got {domain!r}")
        if not 0 <= domain <= MAX_DOMAIN_ID:
            raise ValueError(f"domain_id must be in 0..{MAX_DOMAIN_ID}, got {domain}")
        timeout = self.service_timeout_s
        if not (isinstance(timeout, int | float) and math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"service_timeout_s must be a positive number, got {timeout!r}")

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None, **overrides: Any) -> DdsOptions:
        """Options from the environment, then ``overrides`` (keyword = attribute).

        ``REDUNDANCY_DDS_NAMESPACE``; ``REDUNDANCY_DDS_DOMAIN`` (else ``ROS_DOMAIN_ID``, else 0);
        ``REDUNDANCY_DDS_TIMED`` (``true``/``false``); ``REDUNDANCY_DDS_TIMEOUT_S``.
        """
        env = os.environ if environ is None else environ
        values: dict[str, Any] = {}
        if env.get(ENV_NAMESPACE):
            values["namespace"] = env[ENV_NAMESPACE]
        domain = env.get(ENV_DOMAIN) or env.get("ROS_DOMAIN_ID")
        if domain:
            try:
                values["domain_id"] = int(domain)
            except ValueError:
                raise ValueError(f"invalid DDS domain id {domain!r}: expected 0..232") from None
        if env.get(ENV_TIMED):
            values["timed"] = env[ENV_TIMED].strip().lower() in _TRUE
        if env.get(ENV_TIMEOUT):
            values["service_timeout_s"] = float(env[ENV_TIMEOUT])
        values.update(overrides)
        return cls(**values)


def _data_qos(depth: int) -> Qos:
    return Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(depth),
    )


_REQUEST_QOS = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(SERVICE_DEPTH),
)
_REPLY_QOS = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(SERVICE_DEPTH),
)


def _depth(policy: ConnectorPolicy) -> int:
    return policy.length if policy.kind == "fifo" else 1


def _delete(entity: Any) -> None:
    """Delete a Cyclone DDS entity now (its Python wrapper forgets it, so no second delete)."""
    if entity is None:
        return
    try:
        children = entity.get_children()
    except (DDSException, AttributeError):
        children = []
    for child in children:
        if child is not None:
            _delete(child)
    try:
        entity.__del__()
    except Exception:  # an entity already gone in C
        logger.debug("deleting %r failed", entity, exc_info=True)


def _publications_matched(writer: DataWriter[Any]) -> int:
    """Readers matched by ``writer`` now."""
    status = writer.get_publication_matched_status()  # type: ignore[no-untyped-call]
    return int(status.current_count)


def _subscriptions_matched(reader: DataReader[Any]) -> int:
    """Writers matched by ``reader`` now."""
    status = reader.get_subscription_matched_status()  # type: ignore[no-untyped-call]
    return int(status.current_count)


def _take_serialized(reader: DataReader[Any]) -> tuple[list[bytes], bool]:
    """Take up to ``_TAKE`` samples of ``reader`` as their CDR bytes (with the encapsulation
    header), without decoding them — what ``DataReader.take`` does before it deserializes
    (cyclonedds 0.10–11) — and whether that was all. Samples without data (disposals) are
    left out."""
    taken = ddspy_take(reader._ref, _ANY, _TAKE)
    if isinstance(taken, int):
        raise DDSException(taken, f"Occurred while taking data in {reader!r}")
    return [data for data, info in taken if info.valid_data], len(taken) < _TAKE


def _request_header(data: bytes) -> tuple[int, int] | None:
    """``(guid, seq)`` of a serialized request (the first two fields after the 4-byte
    encapsulation header), ``None`` if it is too short."""
    if len(data) < 4 + _HEADER.size:
        return None
    header = _HEADER if data[1] & 1 else _HEADER_BE  # the representation's low bit: little-endian
    guid, seq = header.unpack_from(data, 4)
    return int(guid), int(seq)


class _Publication:
    """The one writer of a local out-port's topic, shared by the port's connectors."""

    def __init__(
        self, transport: DdsTransport, source: OutPort[Any], codec: ValueCodec, depth: int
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
        _delete(self.writer)
        self.depth = depth
        self.writer = self.transport._writer(self.topic_name, depth)

    def write(self, value: Any, stamp: float) -> None:
        self.writer.write(self.codec.to_message(value, stamp, self.transport.timed))
        self.written += 1


class _Subscription:
    """A reader of an out-port's topic feeding one local in-port."""

    def __init__(
        self, transport: DdsTransport, topic_name: str, target: InPort[Any], codec: ValueCodec
    ) -> None:
        self.topic_name = topic_name
        self.target = target
        self.codec = codec
        self.depth = _depth(target.policy)
        self.reader: DataReader[Any] = transport._reader(topic_name, self.depth)
        self.data_type = transport._data_type
        self.condition = ReadCondition(self.reader, _ANY)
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
            batch, done = _take_serialized(self.reader)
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
        publication: _Publication | None,
        subscriptions: Sequence[_Subscription],
        transport: DdsTransport,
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


class _Server:
    """The request reader and reply writer of a local provided service port."""

    def __init__(
        self, transport: DdsTransport, provider: ProvidedService[Any], codec: ServiceCodec
    ) -> None:
        ns = transport.namespace
        self.provider = provider
        self.codec = codec
        self.request_topic = request_topic(ns, provider.owner, provider.name)
        self.reply_topic = reply_topic(ns, provider.owner, provider.name)
        request = transport._topic(self.request_topic, codec.request_type)
        reply = transport._topic(self.reply_topic, codec.reply_type)
        self.reader: DataReader[Any] = DataReader(transport.participant, request, _REQUEST_QOS)
        self.writer: DataWriter[Any] = DataWriter(transport.participant, reply, _REPLY_QOS)
        self.condition = ReadCondition(self.reader, _ANY)
        self.clock = transport.clock
        self.served = 0
        self.max_request_bytes = MAX_REQUEST_BYTES
        self.refusals = Refusals(provider.full_name, logger, "request")
        """Requests answered with an error status (``BAD_REQUEST``, ``UNKNOWN_OPERATION``),
        logged once per episode; ``refusals.count``."""
        self.remote_consumers: set[str] = set()
        """Consumer ports of other processes bound to this provider (by the system file)."""

    def serve(self) -> int:
        count = 0
        while True:
            batch, done = _take_serialized(self.reader)
            for data in batch:
                self._answer_serialized(data)
                count += 1
            if done:
                self.served += count
                return count

    def _answer_serialized(self, data: bytes) -> None:
        if len(data) > self.max_request_bytes:
            why = f"a request of {len(data)} bytes (at most {self.max_request_bytes} are decoded)"
            self._refuse_serialized(data, why)
            return
        try:
            message = self.codec.request_type.deserialize(data)
        except Exception as error:  # anything a foreign writer sends must not stop us
            why = f"cannot decode the request: {type(error).__name__}: {error}"
            self._refuse_serialized(data, why)
            return
        self._answer(message)

    def _refuse_serialized(self, data: bytes, why: str) -> None:
        """A request that cannot be decoded: a ``BAD_REQUEST`` reply if its header can be read."""
        text = f"{self.provider.full_name}: {why}"
        self.refusals.refuse(text, self.clock.now)
        header = _request_header(data)
        if header is not None:
            self._reply(*header, CallStatus.BAD_REQUEST, text, None)

    def _error(self, guid: int, seq: int, status: CallStatus, text: str) -> None:
        self.refusals.refuse(text, self.clock.now)
        self._reply(guid, seq, status, text, None)

    def _reply(self, guid: int, seq: int, status: CallStatus, error: str, result: Any) -> None:
        try:
            reply = self.codec.encode_reply(guid, seq, status, error, result)
        except MarshalError as problem:
            reply = self.codec.encode_reply(guid, seq, CallStatus.BAD_RESULT, str(problem), None)
        self.writer.write(reply)

    def _answer(self, message: Any) -> None:
        guid, seq = int(message.guid), int(message.seq)
        name = self.provider.full_name
        try:
            call = self.codec.decode_request(message)
        except UnknownOperationError as error:
            self._error(guid, seq, CallStatus.UNKNOWN_OPERATION, f"{name}: {error}")
            return
        except Exception as error:
            text = f"{name} cannot decode the request: {type(error).__name__}: {error}"
            self._error(guid, seq, CallStatus.BAD_REQUEST, text)
            return
        method = None
        for method_name in call.method_names():
            candidate = getattr(self.provider.implementation, method_name, None)
            if not method_name.startswith("_") and callable(candidate):
                method = candidate
                break
        if method is None:
            text = (
                f"{self.provider.interface} provided by {name!r} has no operation "
                f"{call.operation!r}"
            )
            self._error(guid, seq, CallStatus.UNKNOWN_OPERATION, text)
            return
        self.refusals.accept(self.clock.now)
        try:
            result = method(*call.args, **dict(call.kwargs))
        except Exception as error:
            text = f"{type(error).__name__}: {error}"
            logger.warning("%s: %s raised %s", name, call.operation, text)
            self._reply(guid, seq, CallStatus.PROVIDER_ERROR, text, None)
            return
        self._reply(guid, seq, CallStatus.OK, "", result)

    def entities(self) -> list[Any]:
        return [self.condition, self.reader, self.writer]


class DdsServiceChannel:
    """A consumer's channel to a provider over DDS: one request/reply exchange per call.

    A call waits (up to ``timeout_s``) for the provider's request reader and reply writer to
    be matched, raising :class:`~redundancy.rtc.errors.ServiceUnavailable` if none shows up,
    then for the reply with its ``seq``, raising
    :class:`~redundancy.rtc.dds.errors.ServiceTimeout` if it does not come. While it waits in
    the execution thread it answers the requests to this process's own providers, so two
    components of one process (or two processes calling each other) cannot deadlock.
    """

    def __init__(
        self,
        transport: DdsTransport,
        consumer: RequiredService[Any],
        provider_owner: str,
        provider_port: str,
        interface: str,
        codec: ServiceCodec,
        timeout_s: float,
    ) -> None:
        ns = transport.namespace
        self.consumer = consumer
        self.provider_name = f"{provider_owner}.{provider_port}"
        self.interface = interface
        self.codec = codec
        self.timeout_s = float(timeout_s)
        self.request_topic = request_topic(ns, provider_owner, provider_port)
        self.reply_topic = reply_topic(ns, provider_owner, provider_port)
        self.guid = secrets.randbits(64) or 1
        self.calls = 0
        self._seq = 0
        self._transport = transport
        self._lock = threading.Lock()
        request = transport._topic(self.request_topic, codec.request_type)
        reply = transport._topic(self.reply_topic, codec.reply_type)
        self._writer: DataWriter[Any] = DataWriter(transport.participant, request, _REQUEST_QOS)
        self._reader: DataReader[Any] = DataReader(transport.participant, reply, _REPLY_QOS)
        self._condition = ReadCondition(self._reader, _ANY)
        self._ws_reply = WaitSet(transport.participant)
        self._ws_reply.attach(self._condition)
        self._ws_pump = WaitSet(transport.participant)
        self._ws_pump.attach(self._condition)
        self._closed = False

    @property
    def matched(self) -> bool:
        """Whether a provider's request reader and reply writer are matched."""
        return _publications_matched(self._writer) > 0 and _subscriptions_matched(self._reader) > 0

    def wait_for_provider(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` for a provider; whether one is matched."""
        deadline = time.perf_counter() + timeout_s
        while not self.matched:
            if time.perf_counter() >= deadline:
                return False
            self._pump()
            time.sleep(0.002)
        return True

    def _pump(self) -> bool:
        transport = self._transport
        if transport._may_serve():
            transport.serve_requests()
            return True
        return False

    def call(self, operation: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        """Call ``operation`` on the provider and return its result (see the class)."""
        if self._closed:
            raise ServiceUnavailable(f"the DDS channel of {self.consumer.full_name} is closed")
        wire = self.codec.wire_operation(operation)
        with self._lock:
            self._seq += 1
            seq = self._seq
            request = self.codec.encode_request(self.guid, seq, operation, args, kwargs)
            deadline = time.perf_counter() + self.timeout_s
            self._await_provider(deadline, wire)
            self._writer.write(request)
            self.calls += 1
            status, error, result = self._await_reply(seq, deadline, wire)
        if status == CallStatus.OK:
            return result
        where = f"{self.provider_name}.{wire}"
        if status == CallStatus.UNKNOWN_OPERATION:
            raise UnknownOperationError(error)
        if status == CallStatus.BAD_REQUEST:
            raise MarshalError(f"{where}: {error}")
        error_type, _, message = error.partition(": ")
        raise RemoteServiceError(f"{where} failed: {error}", error_type, message)

    def _describe(self) -> str:
        t = self._transport
        return (
            f"{self.interface} provider {self.provider_name} (topic {self.request_topic!r}, "
            f"namespace {t.namespace!r}, domain {t.options.domain_id})"
        )

    def _await_provider(self, deadline: float, operation: str) -> None:
        while not self.matched:
            self._pump()
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                raise ServiceUnavailable(
                    f"{self.consumer.full_name} cannot call {operation}: no {self._describe()} "
                    f"was discovered within {self.timeout_s:g} s — is it running?"
                )
            time.sleep(min(remaining, 0.002))

    def _take_reply(self, seq: int) -> tuple[int, str, Any] | None:
        found: tuple[int, str, Any] | None = None
        while True:
            batch, done = _take_serialized(self._reader)
            for data in batch:
                if _request_header(data) != (self.guid, seq):
                    continue  # another client's, an older call's, or too short
                try:
                    found = self.codec.decode_reply(self.codec.reply_type.deserialize(data))
                except Exception as error:  # a foreign writer's reply must not stop the caller
                    logger.warning(
                        "%s: ignoring a reply on %s that does not decode: %s: %s",
                        self.consumer.full_name,
                        self.reply_topic,
                        type(error).__name__,
                        error,
                    )
            if done:
                return found

    def _await_reply(self, seq: int, deadline: float, operation: str) -> tuple[int, str, Any]:
        while True:
            found = self._take_reply(seq)
            if found is not None:
                return found
            pumping = self._pump()
            if pumping and self._condition.is_triggered():
                continue
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                raise ServiceTimeout(
                    f"{self.consumer.full_name}: {operation} got no reply from the "
                    f"{self._describe()} within {self.timeout_s:g} s"
                )
            (self._ws_pump if pumping else self._ws_reply).wait(_ns(remaining))

    def close(self) -> None:
        """Release the channel (a later call raises ``ServiceUnavailable``)."""
        if self._closed:
            return
        self._closed = True
        self._transport._forget_client(self)
        for entity in self.entities():
            _delete(entity)

    def entities(self) -> list[Any]:
        return [self._ws_reply, self._ws_pump, self._condition, self._reader, self._writer]

    def attach_server(self, server: _Server) -> None:
        self._ws_pump.attach(server.condition)


class _RemoteConsumerChannel:
    """What a consumer port of another process is bound to here: it cannot call from here."""

    def __init__(self, consumer: RequiredService[Any]) -> None:
        self._consumer = consumer

    def call(self, operation: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        raise ServiceUnavailable(
            f"{self._consumer.full_name} belongs to a component of another process: it cannot "
            f"call {operation!r} from this one"
        )

    def close(self) -> None:
        """Nothing to release."""


class DdsTransport:
    """Data and service ports over Cyclone DDS (registered as ``"dds"``; see the module).

    Args:
        clock: the clock that stamps arrivals (``clock.now``), normally the system's.
        options: namespace, domain, variant, service time-out (default
            :meth:`DdsOptions.from_env`).
        local: names of the components hosted by this process; ``None`` hosts all.

    Raises:
        DdsUnavailable: Cyclone DDS could not create a participant.
    """

    name = "dds"

    def __init__(
        self,
        clock: Clock | None = None,
        options: DdsOptions | None = None,
        *,
        local: Iterable[str] | None = None,
    ) -> None:
        self.clock = clock if clock is not None else Clock()
        self.options = options if options is not None else DdsOptions.from_env()
        self.config = apply_default_config()
        """The ``CYCLONEDDS_URI`` in effect (a file URI or XML text)."""
        self.local: frozenset[str] | None = frozenset(local) if local is not None else None
        try:
            self.participant = DomainParticipant(self.options.domain_id)
        except DDSException as error:
            raise DdsUnavailable(
                f"Cyclone DDS cannot create a participant in domain {self.options.domain_id} "
                f"(CYCLONEDDS_URI={self.config!r}): {error}"
            ) from error
        self._data_type: type[Any] = (
            TimedFloat64MultiArray if self.options.timed else Float64MultiArray
        )
        self._topics: dict[str, Topic[Any]] = {}
        self._publications: dict[str, _Publication] = {}
        self._subscriptions: list[_Subscription] = []
        self._servers: dict[str, _Server] = {}
        self._clients: list[DdsServiceChannel] = []
        self._connectors: list[DdsConnector] = []
        self._guard = GuardCondition(self.participant)
        self._ws_services = WaitSet(self.participant)
        self._ws_services.attach(self._guard)
        self._ws_all = WaitSet(self.participant)
        self._ws_all.attach(self._guard)
        self._lock = threading.RLock()
        self._exec_thread: int | None = None
        self.closed = False

    def __repr__(self) -> str:
        variant = "timed" if self.timed else "plain"
        hosts = "all" if self.local is None else sorted(self.local)
        return (
            f"DdsTransport(namespace={self.namespace!r}, domain={self.options.domain_id}, "
            f"{variant}, local={hosts})"
        )

    def __enter__(self) -> DdsTransport:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ properties
    @property
    def namespace(self) -> str:
        return self.options.namespace

    @property
    def timed(self) -> bool:
        return self.options.timed

    @property
    def data_type_name(self) -> str:
        """The DDS type name of the data topics."""
        return TIMED_FLOAT64_MULTI_ARRAY if self.timed else FLOAT64_MULTI_ARRAY

    def hosts(self, component: str) -> bool:
        """Whether ``component`` runs in this process."""
        return self.local is None or component in self.local

    @property
    def connectors(self) -> tuple[DdsConnector, ...]:
        return tuple(self._connectors)

    @property
    def refused_requests(self) -> dict[str, int]:
        """Requests each local provider answered with an error status (``BAD_REQUEST``,
        ``UNKNOWN_OPERATION``), by ``'Component.port'``."""
        return {name: server.refusals.count for name, server in self._servers.items()}

    @property
    def topics(self) -> dict[str, str]:
        """Topic name → DDS type name of every topic this transport uses."""
        return {name: topic.get_type_name() for name, topic in self._topics.items()}

    # ------------------------------------------------------------------ entities
    def _check_open(self) -> None:
        if self.closed:
            raise WiringError("the DDS transport is closed")

    def _topic(self, name: str, data_type: type[Any]) -> Topic[Any]:
        topic = self._topics.get(name)
        if topic is None:
            topic = Topic(self.participant, name, data_type)
            self._topics[name] = topic
        elif topic.data_type is not data_type:
            raise WiringError(
                f"topic {name!r} is already used with type {topic.data_type.__name__}, "
                f"not {data_type.__name__}"
            )
        return topic

    def _writer(self, topic_name: str, depth: int) -> DataWriter[Any]:
        topic = self._topic(topic_name, self._data_type)
        return DataWriter(self.participant, topic, _data_qos(depth))

    def _reader(self, topic_name: str, depth: int) -> DataReader[Any]:
        topic = self._topic(topic_name, self._data_type)
        return DataReader(self.participant, topic, _data_qos(depth))

    # ------------------------------------------------------------------ Transport protocol
    def open_connector(
        self,
        source: OutPort[T],
        targets: Sequence[InPort[T]],
        policy: ConnectorPolicy | None,
    ) -> DdsConnector:
        """Publish ``source`` (if local) and subscribe the local ``targets`` to its topic."""
        self._check_open()
        codec = value_codec(source.value_type)
        if codec is None:
            raise WiringError(_cannot_carry(source.full_name, source.value_type))
        topic = data_topic(self.namespace, source.owner, source.name)
        target_codecs = []
        for target in targets:
            target_codec = value_codec(target.value_type)
            if target_codec is None:
                raise WiringError(_cannot_carry(target.full_name, target.value_type))
            target_codecs.append(target_codec)
        depth = max((_depth(policy or t.policy) for t in targets), default=1)
        with self._lock:
            publication = None
            if self.hosts(source.owner):
                publication = self._publications.get(source.full_name)
                if publication is None:
                    publication = _Publication(self, source, codec, depth)
                    self._publications[source.full_name] = publication
                else:
                    publication.grow(depth)
            subscriptions = []
            for target, target_codec in zip(targets, target_codecs, strict=True):
                if self.hosts(target.owner):
                    if policy is not None:
                        target.set_policy(policy)
                    subscriptions.append(self._subscribe(topic, target, target_codec))
            connector = DdsConnector(
                source, targets, policy, topic, publication, subscriptions, self
            )
            if publication is not None:
                publication.connectors.append(connector)
            self._connectors.append(connector)
        return connector

    def _subscribe(self, topic: str, target: InPort[Any], codec: ValueCodec) -> _Subscription:
        subscription = _Subscription(self, topic, target, codec)
        self._subscriptions.append(subscription)
        self._ws_all.attach(subscription.condition)
        return subscription

    def open_service(
        self, consumer: RequiredService[Any], provider: ProvidedService[Any]
    ) -> ServiceChannel:
        """Serve ``provider`` (if local, once) and give a local ``consumer`` a DDS channel."""
        self._check_open()
        codec = service_codec(provider.interface)
        with self._lock:
            if self.hosts(provider.owner) and provider.full_name not in self._servers:
                self.serve(provider, codec)
            if not self.hosts(consumer.owner):
                server = self._servers.get(provider.full_name)
                if server is not None:
                    server.remote_consumers.add(consumer.full_name)
                return _RemoteConsumerChannel(consumer)
            return self.client(consumer, provider.owner, provider.name, provider.interface)

    # ------------------------------------------------------------------ direct use
    def serve(self, provider: ProvidedService[Any], codec: ServiceCodec | None = None) -> None:
        """Answer the requests to ``provider`` (a local provided service port)."""
        self._check_open()
        codec = codec if codec is not None else service_codec(provider.interface)
        with self._lock:
            if provider.full_name in self._servers:
                return
            server = _Server(self, provider, codec)
            self._servers[provider.full_name] = server
            self._ws_services.attach(server.condition)
            self._ws_all.attach(server.condition)
            for client in self._clients:
                client.attach_server(server)

    def client(
        self,
        consumer: RequiredService[Any],
        provider_component: str,
        provider_port: str,
        interface: str | None = None,
        timeout_s: float | None = None,
    ) -> DdsServiceChannel:
        """A channel from ``consumer`` to the provided port ``provider_component.provider_port``."""
        self._check_open()
        interface = interface if interface is not None else consumer.interface
        timeout = timeout_s if timeout_s is not None else self.options.service_timeout_s
        with self._lock:
            channel = DdsServiceChannel(
                self,
                consumer,
                provider_component,
                provider_port,
                interface,
                service_codec(interface),
                timeout,
            )
            for server in self._servers.values():
                channel.attach_server(server)
            self._clients.append(channel)
        return channel

    def publish(self, source: OutPort[Any]) -> DdsConnector:
        """Publish a local out-port that no connection names, so that observers (loggers,
        ``ros2 topic echo``) can subscribe to it; returns its (target-less) connector."""
        connector = self.open_connector(source, [], None)
        source.connectors.append(connector)
        return connector

    def observe(
        self,
        path: str,
        value_type: type[Any] = TimedDoubleSeq,
        policy: ConnectorPolicy = NEWEST,
    ) -> InPort[Any]:
        """An in-port fed by the out-port ``'Component.port'`` (of any process), for monitors
        and tests: it fills on :meth:`poll` like a component's in-port."""
        self._check_open()
        component, _, port_name = path.partition(".")
        codec = value_codec(value_type)
        if not port_name:
            raise WiringError(f"expected an out-port as 'Component.port', got {path!r}")
        if codec is None:
            raise WiringError(_cannot_carry(path, value_type))
        port: InPort[Any] = InPort(port_name, value_type, component, policy)
        with self._lock:
            self._subscribe(data_topic(self.namespace, component, port_name), port, codec)
        return port

    # ------------------------------------------------------------------ polling
    def _may_serve(self) -> bool:
        thread = self._exec_thread
        return thread is None or thread == threading.get_ident()

    def serve_requests(self) -> int:
        """Answer the pending service requests of the local providers; how many."""
        with self._lock:
            return sum(server.serve() for server in list(self._servers.values()))

    def poll(self) -> int:
        """Answer pending requests, then hand every received sample to its in-port (arrival
        time ``clock.now``); the number of requests and samples handled. Call it from the
        execution thread (an attached context does)."""
        with self._lock:
            self._exec_thread = threading.get_ident()
            count = self.serve_requests()
            now = self.clock.now
            for subscription in self._subscriptions:
                count += subscription.deliver(now)
            return count

    def poll_ports(self, ports: Iterable[InPort[Any]]) -> int:
        """Hand the received samples of these in-ports only (no service request is answered,
        no other port is fed); how many."""
        wanted = {id(port) for port in ports}
        with self._lock:
            now = self.clock.now
            return sum(s.deliver(now) for s in self._subscriptions if id(s.target) in wanted)

    def sleep(self, seconds: float) -> None:
        """Sleep ``seconds`` while answering service requests as they arrive, then :meth:`poll`
        (the ``sleep`` of a real-time context). Returns early after :meth:`wake`."""
        self._exec_thread = threading.get_ident()
        deadline = time.perf_counter() + seconds
        while True:
            self.serve_requests()
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                break
            self._ws_services.wait(_ns(remaining))
            if self._guard.take():
                break
        self.poll()

    def wait(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` for data or requests, then :meth:`poll`; what it handled."""
        self._exec_thread = threading.get_ident()
        handled = self.poll()
        if handled:
            return handled
        self._ws_all.wait(_ns(timeout_s))
        self._guard.take()
        return self.poll()

    def wake(self) -> None:
        """End a :meth:`sleep` or :meth:`wait` early (thread- and signal-safe)."""
        if not self.closed:
            self._guard.set(True)

    def attach(self, context: ExecutionContext) -> None:
        """Make ``context`` poll this transport after every step (see the module)."""
        context.add_step_listener(self._after_step)

    def _after_step(self, now: float) -> None:
        self.poll()

    # ------------------------------------------------------------------ matching
    def matched_readers(self, out_port: str) -> int:
        """How many readers (of any process) the writer of the local out-port matches."""
        publication = self._publications.get(out_port)
        if publication is None:
            return 0
        return _publications_matched(publication.writer)

    def matched_writers(self, in_port: InPort[Any]) -> int:
        """How many writers feed the local in-port's reader."""
        for subscription in self._subscriptions:
            if subscription.target is in_port:
                return _subscriptions_matched(subscription.reader)
        return 0

    def unmatched(self) -> list[str]:
        """The local endpoints still missing a peer of another process that the wiring
        expects: an out-port with fewer matched readers than remote targets, an in-port fed
        from elsewhere without a writer, a consumer without a provider, a provider with fewer
        request writers than remote consumers. Empty once everything is discovered."""
        missing: list[str] = []
        for publication in self._publications.values():
            remote = {
                t.full_name
                for c in publication.connectors
                for t in c.targets
                if not self.hosts(t.owner)
            }
            if _publications_matched(publication.writer) < len(remote):
                missing.append(f"{publication.source.full_name} → {', '.join(sorted(remote))}")
        for subscription in self._subscriptions:
            target = subscription.target
            source = target.connector.source if target.connector is not None else None
            if source is not None and self.hosts(source.owner):
                continue
            if _subscriptions_matched(subscription.reader) < 1:
                missing.append(f"{target.full_name} ← {subscription.topic_name}")
        for client in self._clients:
            if not self.hosts(client.provider_name.partition(".")[0]) and not client.matched:
                missing.append(f"{client.consumer.full_name} → {client.provider_name}")
        for server in self._servers.values():
            if _subscriptions_matched(server.reader) < len(server.remote_consumers):
                consumers = ", ".join(sorted(server.remote_consumers))
                missing.append(f"{server.provider.full_name} ← {consumers}")
        return missing

    def wait_for_peers(self, timeout_s: float, stop: Callable[[], bool] | None = None) -> list[str]:
        """Wait up to ``timeout_s`` (or until ``stop()``) until :meth:`unmatched` is empty,
        without polling (nothing is delivered or served meanwhile); what is still missing."""
        deadline = time.perf_counter() + timeout_s
        while True:
            missing = self.unmatched()
            if not missing or time.perf_counter() >= deadline or (stop is not None and stop()):
                return missing
            time.sleep(0.005)

    def wait_until(
        self, condition: Callable[[], bool], timeout_s: float, *, poll: bool = True
    ) -> bool:
        """Poll (when ``poll``) until ``condition()`` holds or ``timeout_s`` passes; whether it
        holds."""
        deadline = time.perf_counter() + timeout_s
        while True:
            if poll:
                self.poll()
            if condition():
                return True
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                return False
            if poll:
                self._ws_all.wait(_ns(min(remaining, 0.01)))
            else:
                time.sleep(min(remaining, 0.005))

    # ------------------------------------------------------------------ closing
    def _close_connector(
        self,
        connector: DdsConnector,
        publication: _Publication | None,
        subscriptions: Sequence[_Subscription],
    ) -> None:
        with self._lock:
            if connector in self._connectors:
                self._connectors.remove(connector)
            for subscription in subscriptions:
                if subscription in self._subscriptions:
                    self._subscriptions.remove(subscription)
                    self._ws_all.detach(subscription.condition)
                    _delete(subscription.condition)
                    _delete(subscription.reader)
            if publication is not None and connector in publication.connectors:
                publication.connectors.remove(connector)
                if not publication.connectors:
                    self._publications.pop(publication.source.full_name, None)
                    _delete(publication.writer)

    def _forget_client(self, client: DdsServiceChannel) -> None:
        with self._lock:
            if client in self._clients:
                self._clients.remove(client)

    def close(self) -> None:
        """Delete every DDS entity and the participant (peers see it leave at once)."""
        with self._lock:
            if self.closed:
                return
            self.closed = True
            entities: list[Any] = [self._ws_services, self._ws_all]
            for client in self._clients:
                entities += client.entities()
            for server in self._servers.values():
                entities += server.entities()
            for subscription in self._subscriptions:
                entities += [subscription.condition, subscription.reader]
            entities += [p.writer for p in self._publications.values()]
            entities += [self._guard, *self._topics.values()]
            for entity in entities:
                _delete(entity)
            _delete(self.participant)
            self._clients.clear()
            self._servers.clear()
            self._subscriptions.clear()
            self._publications.clear()
            self._topics.clear()


def _cannot_carry(port: str, value_type: object) -> str:
    name = getattr(value_type, "__name__", repr(value_type))
    return (
        f"the DDS transport cannot carry {name} (port {port}): it carries "
        f"{', '.join(carried_types())}"
    )


def dds_channel(port: RequiredService[Any]) -> DdsServiceChannel | None:
    """The DDS channel a required service port is bound to, if it is one."""
    channel = port.channel
    return channel if isinstance(channel, DdsServiceChannel) else None
