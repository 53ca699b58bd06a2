"""Transports: how a written value reaches in-ports and a service call reaches its provider.

A transport opens :class:`Connector` objects (an out-port to one or more in-ports) and
:class:`~redundancy.rtc.service.ServiceChannel` objects (a consumer to a provider).
Components never see it: they write to out-ports, read in-ports and call service ports.

:class:`InProcessTransport` (name ``"inproc"``) is the default: delivery is a direct call, in
the writer's thread, during the writer's ``on_execute``. Another transport (DDS, for
processes and machines) implements the same :class:`Transport` protocol — and, to run the
distributed apps, :class:`NetworkTransport` — and is made known with
:func:`register_transport`; see ``docs/rtc.md``.

:func:`connect` and :func:`connect_service` check a connection (directions, value types,
interfaces, single feed of an in-port) before asking the transport to open it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol, TypeVar

from redundancy.rtc.clock import Clock
from redundancy.rtc.errors import UnknownOperationError, WiringError
from redundancy.rtc.ports import Connector, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.sample import Sample
from redundancy.rtc.service import ProvidedService, RequiredService, ServiceChannel

T = TypeVar("T")


class Transport(Protocol):
    """What carries data and service calls between components."""

    name: str

    def open_connector(
        self,
        source: OutPort[T],
        targets: Sequence[InPort[T]],
        policy: ConnectorPolicy | None,
    ) -> Connector[T]:
        """Open a connector from ``source`` to ``targets`` (already checked by :func:`connect`)."""
        ...

    def open_service(
        self, consumer: RequiredService[Any], provider: ProvidedService[Any]
    ) -> ServiceChannel:
        """Open a channel from ``consumer`` to ``provider`` (already checked)."""
        ...


class NetworkTransport(Transport, Protocol):
    """A transport between processes (the DDS one is :class:`~redundancy.rtc.dds.DdsTransport`):
    what the apps use beyond :class:`Transport` — the contract a second network transport
    (ZeroMQ, shared memory, …) implements to run ``redundancy component``, ``redundancy run
    --distributed`` and ``redundancy view --distributed`` unchanged.

    Threads: ports are not thread-safe, so values reach in-ports only in the thread that calls
    :meth:`poll` (or :meth:`wait` / :meth:`sleep`, which poll); :meth:`wake` may be called from
    any thread or a signal handler. Times are seconds."""

    def hosts(self, component: str) -> bool:
        """Whether ``component`` runs in this process (its ports are read and written here)."""
        ...

    def observe(self, path: str, value_type: type[Any], policy: ConnectorPolicy) -> InPort[Any]:
        """An in-port fed by the out-port ``'Component.port'`` of any process (monitors, the
        viewer, the distributed run's recorder); it fills on :meth:`poll`."""
        ...

    def poll(self) -> int:
        """Answer pending service requests of local providers, then hand every received value
        to its in-port (arrival time on the transport's clock); how many were handled."""
        ...

    def wait(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` for data or requests (or :meth:`wake`), then :meth:`poll`."""
        ...

    def sleep(self, seconds: float) -> None:
        """Sleep ``seconds`` while answering service requests as they arrive, then
        :meth:`poll` (a real-time execution context's sleep); returns early after
        :meth:`wake`."""
        ...

    def wake(self) -> None:
        """End a :meth:`sleep` or :meth:`wait` early (thread- and signal-safe)."""
        ...

    def matched_writers(self, in_port: InPort[Any]) -> int:
        """How many writers of other processes feed the local ``in_port`` now."""
        ...

    def wait_for_peers(self, timeout_s: float, stop: Callable[[], bool] | None = None) -> list[str]:
        """Wait up to ``timeout_s`` (or until ``stop()``) until every endpoint the wiring
        expects in another process is matched; what is still missing (empty: all)."""
        ...

    def close(self) -> None:
        """Release everything; peers see this process leave."""
        ...


class InProcessConnector:
    """Direct delivery: ``send`` calls ``receive`` on every target in the writer's thread."""

    def __init__(
        self,
        source: OutPort[T],
        targets: Sequence[InPort[T]],
        policy: ConnectorPolicy | None,
        clock: Clock | None,
    ) -> None:
        self.source: OutPort[Any] = source
        self.targets: tuple[InPort[Any], ...] = tuple(targets)
        self.policy = policy
        self._clock = clock

    def send(self, value: Any, stamp: float) -> None:
        """Hand ``value`` to each target; arrival time is the clock's ``now`` (else ``stamp``)."""
        received = self._clock.now if self._clock is not None else stamp
        sample = Sample(value, stamp, received)  # one for every target (immutable)
        for target in self.targets:
            target.receive_sample(sample)

    def close(self) -> None:
        """Nothing to release in-process."""

    def __repr__(self) -> str:
        targets = ", ".join(t.full_name for t in self.targets)
        return f"InProcessConnector({self.source.full_name} -> {targets})"


class InProcessServiceChannel:
    """Direct call of the provider's implementation."""

    def __init__(self, provider: ProvidedService[Any]) -> None:
        self._provider = provider

    def call(self, operation: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        """Call ``implementation.operation(*args, **kwargs)``."""
        method = getattr(self._provider.implementation, operation, None)
        if operation.startswith("_") or not callable(method):
            raise UnknownOperationError(
                f"{self._provider.interface} provided by {self._provider.full_name!r} "
                f"has no operation {operation!r}"
            )
        return method(*args, **kwargs)

    def close(self) -> None:
        """Nothing to release in-process."""


class InProcessTransport:
    """The embedded default transport (``"inproc"``).

    Args:
        clock: the system clock, read to stamp each arrival. Without one, a sample's arrival
            time is its stamp (delivery is immediate).
    """

    name = "inproc"

    def __init__(self, clock: Clock | None = None) -> None:
        self.clock = clock

    def open_connector(
        self,
        source: OutPort[T],
        targets: Sequence[InPort[T]],
        policy: ConnectorPolicy | None,
    ) -> Connector[T]:
        """Open a direct connector."""
        connector: Connector[T] = InProcessConnector(source, targets, policy, self.clock)
        return connector

    def open_service(
        self, consumer: RequiredService[Any], provider: ProvidedService[Any]
    ) -> ServiceChannel:
        """Open a direct-call channel."""
        return InProcessServiceChannel(provider)


TransportFactory = Callable[[Clock], Transport]

_TRANSPORTS: dict[str, TransportFactory] = {"inproc": InProcessTransport}


def register_transport(name: str, factory: TransportFactory) -> None:
    """Make a transport available to system files (``transport: NAME``).

    ``factory`` receives the system clock and returns the transport.
    """
    _TRANSPORTS[name] = factory


def transport_names() -> list[str]:
    """Names of the registered transports."""
    return sorted(_TRANSPORTS)


def make_transport(name: str, clock: Clock) -> Transport:
    """Instantiate the transport registered as ``name``."""
    try:
        factory = _TRANSPORTS[name]
    except KeyError:
        raise WiringError(
            f"unknown transport {name!r}: expected one of {transport_names()}"
        ) from None
    return factory(clock)


def _type_name(value_type: object) -> str:
    return getattr(value_type, "__name__", repr(value_type))


def _compatible(source_type: object, target_type: object) -> bool:
    if source_type is target_type or target_type is object:
        return True
    try:
        return isinstance(source_type, type) and issubclass(source_type, target_type)  # type: ignore[arg-type]
    except TypeError:
        return source_type == target_type


def check_link(source: OutPort[Any], target: InPort[Any]) -> None:
    """Raise :class:`WiringError` unless ``source`` may feed ``target``.

    The source must be an out-port, the target an in-port not yet fed, and the source's
    value type must be the target's (or a subclass; a target of type ``object`` takes all).
    """
    if not isinstance(source, OutPort):
        raise WiringError(f"{source!r} is not an out-port: a connection starts at an out-port")
    if not isinstance(target, InPort):
        raise WiringError(f"{target!r} is not an in-port: a connection ends at an in-port")
    if not _compatible(source.value_type, target.value_type):
        raise WiringError(
            f"{source.full_name} carries {_type_name(source.value_type)} but "
            f"{target.full_name} expects {_type_name(target.value_type)}"
        )
    if target.connector is not None:
        fed_by = target.connector.source.full_name
        raise WiringError(f"in-port {target.full_name!r} is already fed by {fed_by!r}")


def connect(
    source: OutPort[T],
    targets: InPort[T] | Sequence[InPort[T]],
    policy: ConnectorPolicy | None = None,
    transport: Transport | None = None,
) -> Connector[T]:
    """Connect ``source`` to one or more in-ports and return the connector.

    Args:
        source: the out-port.
        targets: one in-port or several (fan-out).
        policy: buffering of the targets; ``None`` keeps each in-port's declared policy.
        transport: defaults to an :class:`InProcessTransport` without clock.

    Raises:
        WiringError: see :func:`check_link`; also no target, or a target named twice.
    """
    target_list = [targets] if isinstance(targets, InPort) else list(targets)
    if not target_list:
        raise WiringError(f"connection from {getattr(source, 'full_name', source)!r} has no target")
    for target in target_list:
        check_link(source, target)
    if len({id(t) for t in target_list}) != len(target_list):
        raise WiringError(f"connection from {source.full_name!r} names a target twice")
    transport = transport if transport is not None else InProcessTransport()
    connector = transport.open_connector(source, target_list, policy)
    source.connectors.append(connector)
    for target in target_list:
        target.connector = connector
        if policy is not None:
            target.set_policy(policy)
    return connector


def disconnect(connector: Connector[Any]) -> None:
    """Detach ``connector`` from its ports and close it."""
    if connector in connector.source.connectors:
        connector.source.connectors.remove(connector)
    for target in connector.targets:
        if target.connector is connector:
            target.connector = None
    connector.close()


def connect_service(
    consumer: RequiredService[Any],
    provider: ProvidedService[Any],
    transport: Transport | None = None,
) -> None:
    """Bind a consumer service port to a provider of the same interface.

    Raises:
        WiringError: wrong port kinds, different interfaces, or a consumer already bound.
    """
    if not isinstance(consumer, RequiredService):
        raise WiringError(f"{consumer!r} is not a required (consumer) service port")
    if not isinstance(provider, ProvidedService):
        raise WiringError(f"{provider!r} is not a provided service port")
    if consumer.interface != provider.interface:
        raise WiringError(
            f"{consumer.full_name} requires {consumer.interface} but "
            f"{provider.full_name} provides {provider.interface}"
        )
    if consumer.connected:
        raise WiringError(
            f"service port {consumer.full_name!r} is already connected "
            f"to {consumer.provider_name!r}"
        )
    transport = transport if transport is not None else InProcessTransport()
    consumer.bind(transport.open_service(consumer, provider), provider.full_name)
