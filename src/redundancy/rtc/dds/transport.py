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

import threading
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any, TypeVar

from cyclonedds.core import DDSException, GuardCondition, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from redundancy.rtc.clock import Clock
from redundancy.rtc.dds.config import apply_default_config
from redundancy.rtc.dds.entities import delete_entity, publications_matched, subscriptions_matched
from redundancy.rtc.dds.errors import DdsUnavailable
from redundancy.rtc.dds.messages import (
    FLOAT64_MULTI_ARRAY,
    TIMED_FLOAT64_MULTI_ARRAY,
    Float64MultiArray,
    TimedFloat64MultiArray,
    ValueCodec,
    carried_types,
    value_codec,
)
from redundancy.rtc.dds.naming import data_topic
from redundancy.rtc.dds.options import DdsOptions, data_qos, history_depth, nanoseconds
from redundancy.rtc.dds.pubsub import DdsConnector, Publication, Subscription
from redundancy.rtc.dds.request_reply import (
    DdsServiceChannel,
    RemoteConsumerChannel,
    Server,
)
from redundancy.rtc.dds.services import ServiceCodec, service_codec
from redundancy.rtc.errors import WiringError
from redundancy.rtc.execution import ExecutionContext
from redundancy.rtc.ports import NEWEST, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.service import ProvidedService, RequiredService, ServiceChannel
from redundancy.rtc.timed import TimedDoubleSeq
from redundancy.rtc.transport import NetworkTransport

__all__ = ["DdsTransport"]

T = TypeVar("T")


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
        self._publications: dict[str, Publication] = {}
        self._subscriptions: list[Subscription] = []
        self._servers: dict[str, Server] = {}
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
        return DataWriter(self.participant, topic, data_qos(depth))

    def _reader(self, topic_name: str, depth: int) -> DataReader[Any]:
        topic = self._topic(topic_name, self._data_type)
        return DataReader(self.participant, topic, data_qos(depth))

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
        depth = max((history_depth(policy or t.policy) for t in targets), default=1)
        with self._lock:
            publication = None
            if self.hosts(source.owner):
                publication = self._publications.get(source.full_name)
                if publication is None:
                    publication = Publication(self, source, codec, depth)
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

    def _subscribe(self, topic: str, target: InPort[Any], codec: ValueCodec) -> Subscription:
        subscription = Subscription(self, topic, target, codec)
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
                return RemoteConsumerChannel(consumer)
            return self.client(consumer, provider.owner, provider.name, provider.interface)

    # ------------------------------------------------------------------ direct use
    def serve(self, provider: ProvidedService[Any], codec: ServiceCodec | None = None) -> None:
        """Answer the requests to ``provider`` (a local provided service port)."""
        self._check_open()
        codec = codec if codec is not None else service_codec(provider.interface)
        with self._lock:
            if provider.full_name in self._servers:
                return
            server = Server(self, provider, codec)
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
            self._ws_services.wait(nanoseconds(remaining))
            if self._guard.take():
                break
        self.poll()

    def wait(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` for data or requests, then :meth:`poll`; what it handled."""
        self._exec_thread = threading.get_ident()
        handled = self.poll()
        if handled:
            return handled
        self._ws_all.wait(nanoseconds(timeout_s))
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
        return publications_matched(publication.writer)

    def matched_writers(self, in_port: InPort[Any]) -> int:
        """How many writers feed the local in-port's reader."""
        for subscription in self._subscriptions:
            if subscription.target is in_port:
                return subscriptions_matched(subscription.reader)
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
            if publications_matched(publication.writer) < len(remote):
                missing.append(f"{publication.source.full_name} → {', '.join(sorted(remote))}")
        for subscription in self._subscriptions:
            target = subscription.target
            source = target.connector.source if target.connector is not None else None
            if source is not None and self.hosts(source.owner):
                continue
            if subscriptions_matched(subscription.reader) < 1:
                missing.append(f"{target.full_name} ← {subscription.topic_name}")
        for client in self._clients:
            if not self.hosts(client.provider_name.partition(".")[0]) and not client.matched:
                missing.append(f"{client.consumer.full_name} → {client.provider_name}")
        for server in self._servers.values():
            if subscriptions_matched(server.reader) < len(server.remote_consumers):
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
                self._ws_all.wait(nanoseconds(min(remaining, 0.01)))
            else:
                time.sleep(min(remaining, 0.005))

    # ------------------------------------------------------------------ closing
    def _close_connector(
        self,
        connector: DdsConnector,
        publication: Publication | None,
        subscriptions: Sequence[Subscription],
    ) -> None:
        with self._lock:
            if connector in self._connectors:
                self._connectors.remove(connector)
            for subscription in subscriptions:
                if subscription in self._subscriptions:
                    self._subscriptions.remove(subscription)
                    self._ws_all.detach(subscription.condition)
                    delete_entity(subscription.condition)
                    delete_entity(subscription.reader)
            if publication is not None and connector in publication.connectors:
                publication.connectors.remove(connector)
                if not publication.connectors:
                    self._publications.pop(publication.source.full_name, None)
                    delete_entity(publication.writer)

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
                delete_entity(entity)
            delete_entity(self.participant)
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


def _implements_the_contract(transport: DdsTransport) -> NetworkTransport:
    """Never called: mypy checks here that :class:`DdsTransport` is a
    :class:`~redundancy.rtc.transport.NetworkTransport`."""
    return transport
