"""One component of a system file in this process, the others elsewhere: a *node*.

:func:`build_node` builds the component ``name`` of a parsed system file (type, ``config:``,
overrides) and wires every connection that touches it through a
:class:`~redundancy.rtc.dds.DdsTransport` hosting only that component: its out-ports publish
on their topics, its in-ports subscribe to the topics of the out-ports that feed them, its
provided service ports answer requests, its required ones call the provider's topics. The
ports of the other components are stand-ins that only give the topic names (their value types
are checked in their own processes).

:func:`execution_context` makes a context whose steps poll the transport (and whose real-time
sleep answers service requests): use it instead of ``System.execution_context`` on a system
carried by DDS. :func:`monitor` subscribes to every out-port of a system file, for observers
(loggers, the ``run --distributed`` supervisor).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from redundancy.rtc.component import Component, ComponentState
from redundancy.rtc.dds.transport import DdsTransport
from redundancy.rtc.errors import SourceLocation, SystemFileError, WiringError
from redundancy.rtc.execution import (
    RealTimeExecutionContext,
    SteppedExecutionContext,
)
from redundancy.rtc.ports import NEWEST, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.registry import ComponentRegistry, default_registry
from redundancy.rtc.service import ProvidedService, RequiredService
from redundancy.rtc.system import System, at_location, create_component
from redundancy.rtc.system_file import ContextKind, SystemDescription
from redundancy.rtc.timed import TimedDoubleSeq
from redundancy.rtc.transport import connect, connect_service

__all__ = [
    "STATE_CODES",
    "STATE_PORT",
    "StateAnnouncer",
    "build_node",
    "execution_context",
    "monitor",
    "wait_for_components",
]

STATE_PORT = "_state"
"""The hidden (ROS 2: leading ``_``) topic ``rt/<ns>/<component>/_state`` on which a node
announces its component's lifecycle state: ``[code, pid]`` (codes in :data:`STATE_CODES`)."""

STATE_CODES: dict[ComponentState, float] = {
    ComponentState.CREATED: 0.0,
    ComponentState.INACTIVE: 1.0,
    ComponentState.ACTIVE: 2.0,
    ComponentState.ERROR: 3.0,
}


def build_node(
    description: SystemDescription,
    name: str,
    transport: DdsTransport,
    *,
    config: Mapping[str, Any] | None = None,
    registry: ComponentRegistry | None = None,
    initialize: bool = True,
    publish_all: bool = True,
) -> System:
    """A :class:`~redundancy.rtc.System` of the one component ``name``, wired over DDS.

    Args:
        description: the parsed system file.
        name: the component to host here.
        transport: must host ``name`` (``DdsTransport(local={name})``); its clock becomes the
            system's.
        config: parameter values applied after the file's ``config:``.
        registry: component types (default: the default registry).
        initialize: call ``initialize()`` (``on_initialize``) on the component.
        publish_all: also publish the out-ports that no connection of the file names (as a
            ROS 2 node publishes its topics whoever listens), for observers and loggers.

    Raises:
        SystemFileError: an unknown component or type, a bad parameter, a connection that
            cannot be made, a failure in ``on_initialize`` — at its place in the file.
    """
    registry = registry if registry is not None else default_registry
    specs = {spec.name: spec for spec in description.components}
    spec = specs.get(name)
    if spec is None:
        known = ", ".join(specs) or "none"
        raise SystemFileError(
            f"the system file has no component {name!r} (components: {known})",
            SourceLocation(description.file, 1, 1),
        )
    if not transport.hosts(name):
        raise WiringError(f"{transport!r} does not host {name!r}")
    component = create_component(spec, registry)
    if config:
        with at_location(spec.location):
            component.configure(dict(config))
    system = System(
        description.name,
        transport=transport,
        clock=transport.clock,
        period_s=description.period_s,
        context="realtime",
    )
    system.add(component)
    _wire_data(system, description, component, transport)
    _wire_services(system, description, component, transport)
    if publish_all:
        for port in component.out_ports.values():
            if not port.connectors:
                system.connectors.append(transport.publish(port))
    if initialize:
        try:
            component.initialize()
        except Exception as error:
            raise SystemFileError(
                f"component {name!r} failed in on_initialize: {type(error).__name__}: {error}",
                spec.location,
            ) from error
    return system


def _wire_data(
    system: System, description: SystemDescription, component: Component, transport: DdsTransport
) -> None:
    name = component.name
    for connection in description.data_connections:
        local_targets = [ref for ref in connection.targets if ref.component == name]
        if connection.source.component == name:
            with at_location(connection.source.location):
                source = system.out_port(str(connection.source), "'from'")
            targets: list[InPort[Any]] = []
            for ref in connection.targets:
                if ref.component == name:
                    with at_location(ref.location):
                        targets.append(system.in_port(str(ref), "'to'"))
                else:
                    targets.append(InPort(ref.port, source.value_type, ref.component))
        elif local_targets:
            targets = []
            for ref in local_targets:
                with at_location(ref.location):
                    targets.append(system.in_port(str(ref), "'to'"))
            remote = connection.source
            source = OutPort(remote.port, targets[0].value_type, remote.component)
        else:
            continue
        with at_location(connection.location):
            system.connectors.append(connect(source, targets, connection.policy, transport))


def _wire_services(
    system: System, description: SystemDescription, component: Component, transport: DdsTransport
) -> None:
    name = component.name
    for service in description.service_connections:
        if service.consumer.component == name:
            with at_location(service.consumer.location):
                consumer = system.required_service(str(service.consumer), "'consumer'")
            remote = service.provider
            provider: ProvidedService[Any] = ProvidedService(
                remote.port, consumer.interface, None, remote.component
            )
        elif service.provider.component == name:
            with at_location(service.provider.location):
                provider = system.provided_service(str(service.provider), "'provider'")
            remote = service.consumer
            consumer = RequiredService(remote.port, provider.interface, remote.component)
        else:
            continue
        with at_location(service.location):
            connect_service(consumer, provider, transport)


def execution_context(
    system: System, kind: ContextKind | None = None, period_s: float | None = None
) -> SteppedExecutionContext | RealTimeExecutionContext:
    """An execution context over ``system`` that polls its DDS transport.

    A real-time context sleeps in :meth:`DdsTransport.sleep` (service requests are answered
    while it waits; received data is handed over right before the next step); every context
    also polls after each step. ``kind`` and ``period_s`` default to the system's.
    """
    transport = system.transport
    if not isinstance(transport, DdsTransport):
        raise TypeError(f"the system's transport is {transport!r}, not a DdsTransport")
    kind = kind if kind is not None else system.context
    period = period_s if period_s is not None else system.period_s
    context: SteppedExecutionContext | RealTimeExecutionContext
    if kind == "realtime":
        context = RealTimeExecutionContext(
            system.components, period, system.clock, sleep=transport.sleep
        )
    else:
        context = SteppedExecutionContext(system.components, period, system.clock)
    transport.attach(context)
    return context


def monitor(
    description: SystemDescription,
    transport: DdsTransport,
    *,
    extra: Iterable[str] = (),
    value_type: type[Any] = TimedDoubleSeq,
    policy: ConnectorPolicy = NEWEST,
) -> dict[str, InPort[Any]]:
    """An in-port per out-port of the system file's data connections (and per ``extra``
    ``'Component.port'``: out-ports no connection names, which :func:`build_node` publishes
    too), by ``'Component.port'``.

    They fill on ``transport.poll()`` (arrival times on ``transport.clock``). With a fifo
    ``policy`` every sample is kept until read (a logger); with ``newest`` only the last.
    """
    ports: dict[str, InPort[Any]] = {}
    paths = [str(connection.source) for connection in description.data_connections]
    for path in [*paths, *extra]:
        if path not in ports:
            ports[path] = transport.observe(path, value_type, policy)
    return ports


class StateAnnouncer:
    """Publishes a component's lifecycle state on its ``_state`` topic when it changes.

    Call :meth:`update` after every transition (``redundancy component`` does, and after
    every step); the value is ``TimedDoubleSeq(now, [code, pid])``, kept for late joiners.
    """

    def __init__(self, component: Component, transport: DdsTransport) -> None:
        import os

        self.component = component
        self.port: OutPort[TimedDoubleSeq] = OutPort(STATE_PORT, TimedDoubleSeq, component.name)
        transport.publish(self.port)
        self._clock = transport.clock
        self._pid = float(os.getpid())
        self._last: ComponentState | None = None

    def update(self, now: float | None = None) -> None:
        state = self.component.state
        if state is self._last:
            return
        self._last = state
        stamp = self._clock.now if now is None else now
        self.port.write(TimedDoubleSeq(stamp, [STATE_CODES[state], self._pid]), stamp)


def wait_for_components(
    transport: DdsTransport,
    names: Iterable[str],
    timeout_s: float,
    minimum: ComponentState = ComponentState.INACTIVE,
    stop: Callable[[], bool] | None = None,
) -> list[str]:
    """Wait up to ``timeout_s`` until every component of ``names`` has announced a state of
    at least ``minimum`` (INACTIVE: built and initialized; ACTIVE; ERROR counts as ready too);
    the names still missing (early if ``stop()``). Only the ``_state`` topics are read
    meanwhile: no data port is fed and no service request answered."""
    least = STATE_CODES[minimum]
    ports = {name: transport.observe(f"{name}.{STATE_PORT}") for name in names}

    def missing() -> list[str]:
        return [
            name
            for name, port in ports.items()
            if port.latest is None or port.latest.value.data[0] < least
        ]

    deadline = time.perf_counter() + timeout_s
    while missing() and time.perf_counter() < deadline and not (stop is not None and stop()):
        time.sleep(0.005)
        transport.poll_ports(ports.values())
    return missing()
