"""Service ports over DDS: the request reader and reply writer of a local provider
(:class:`Server`), a consumer's request/reply channel (:class:`DdsServiceChannel`), and what a
consumer of another process is bound to here (see :mod:`redundancy.rtc.dds.transport`)."""

from __future__ import annotations

import logging
import secrets
import struct
import threading
import time
from typing import Any, Protocol

from cyclonedds.core import ReadCondition, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from redundancy.rtc.clock import Clock
from redundancy.rtc.dds.entities import (
    ANY_SAMPLE,
    delete_entity,
    publications_matched,
    subscriptions_matched,
    take_serialized,
)
from redundancy.rtc.dds.errors import MarshalError, RemoteServiceError, ServiceTimeout
from redundancy.rtc.dds.naming import reply_topic, request_topic
from redundancy.rtc.dds.options import (
    MAX_REQUEST_BYTES,
    REPLY_QOS,
    REQUEST_QOS,
    DdsOptions,
    nanoseconds,
)
from redundancy.rtc.dds.services import CallStatus, ServiceCodec
from redundancy.rtc.errors import ServiceUnavailable, UnknownOperationError
from redundancy.rtc.guard import Refusals
from redundancy.rtc.service import ProvidedService, RequiredService

__all__ = [
    "DdsServiceChannel",
    "RemoteConsumerChannel",
    "Server",
    "ServiceHost",
    "dds_channel",
    "request_header",
]

logger = logging.getLogger("redundancy.rtc.dds")

_HEADER = struct.Struct("<Qq")
_HEADER_BE = struct.Struct(">Qq")


class ServiceHost(Protocol):
    """What servers and service channels need of their transport."""

    participant: DomainParticipant
    clock: Clock
    options: DdsOptions

    @property
    def namespace(self) -> str: ...

    def _topic(self, name: str, data_type: type[Any]) -> Topic[Any]: ...

    def _may_serve(self) -> bool: ...

    def serve_requests(self) -> int: ...

    def _forget_client(self, client: DdsServiceChannel) -> None: ...


def request_header(data: bytes) -> tuple[int, int] | None:
    """``(guid, seq)`` of a serialized request (the first two fields after the 4-byte
    encapsulation header), ``None`` if it is too short."""
    if len(data) < 4 + _HEADER.size:
        return None
    header = _HEADER if data[1] & 1 else _HEADER_BE  # the representation's low bit: little-endian
    guid, seq = header.unpack_from(data, 4)
    return int(guid), int(seq)


class Server:
    """The request reader and reply writer of a local provided service port."""

    def __init__(
        self, transport: ServiceHost, provider: ProvidedService[Any], codec: ServiceCodec
    ) -> None:
        ns = transport.namespace
        self.provider = provider
        self.codec = codec
        self.request_topic = request_topic(ns, provider.owner, provider.name)
        self.reply_topic = reply_topic(ns, provider.owner, provider.name)
        request = transport._topic(self.request_topic, codec.request_type)
        reply = transport._topic(self.reply_topic, codec.reply_type)
        self.reader: DataReader[Any] = DataReader(transport.participant, request, REQUEST_QOS)
        self.writer: DataWriter[Any] = DataWriter(transport.participant, reply, REPLY_QOS)
        self.condition = ReadCondition(self.reader, ANY_SAMPLE)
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
            batch, done = take_serialized(self.reader)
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
        header = request_header(data)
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
        transport: ServiceHost,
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
        self._writer: DataWriter[Any] = DataWriter(transport.participant, request, REQUEST_QOS)
        self._reader: DataReader[Any] = DataReader(transport.participant, reply, REPLY_QOS)
        self._condition = ReadCondition(self._reader, ANY_SAMPLE)
        self._ws_reply = WaitSet(transport.participant)
        self._ws_reply.attach(self._condition)
        self._ws_pump = WaitSet(transport.participant)
        self._ws_pump.attach(self._condition)
        self._closed = False

    @property
    def matched(self) -> bool:
        """Whether a provider's request reader and reply writer are matched."""
        return publications_matched(self._writer) > 0 and subscriptions_matched(self._reader) > 0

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
            batch, done = take_serialized(self._reader)
            for data in batch:
                if request_header(data) != (self.guid, seq):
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
            (self._ws_pump if pumping else self._ws_reply).wait(nanoseconds(remaining))

    def close(self) -> None:
        """Release the channel (a later call raises ``ServiceUnavailable``)."""
        if self._closed:
            return
        self._closed = True
        self._transport._forget_client(self)
        for entity in self.entities():
            delete_entity(entity)

    def entities(self) -> list[Any]:
        return [self._ws_reply, self._ws_pump, self._condition, self._reader, self._writer]

    def attach_server(self, server: Server) -> None:
        self._ws_pump.attach(server.condition)


class RemoteConsumerChannel:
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


def dds_channel(port: RequiredService[Any]) -> DdsServiceChannel | None:
    """The DDS channel a required service port is bound to, if it is one."""
    channel = port.channel
    return channel if isinstance(channel, DdsServiceChannel) else None
