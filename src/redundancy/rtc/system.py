"""A system: named components, their connections, an execution order and a clock.

Build one in code (:meth:`System.add`, :meth:`System.connect`, …) or from a system file
with :func:`load_system`, which reports every problem as a
:class:`~redundancy.rtc.errors.SystemFileError` at its file and line: an unknown component
type, port or parameter, a port of the wrong direction or value type, an in-port fed twice,
interfaces that differ, a component failing in ``on_initialize``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from redundancy.rtc.clock import Clock
from redundancy.rtc.component import Component, ComponentState
from redundancy.rtc.errors import ParameterError, SourceLocation, SystemFileError, WiringError
from redundancy.rtc.execution import (
    ExecutionContext,
    RealTimeExecutionContext,
    SteppedExecutionContext,
)
from redundancy.rtc.naming import split_port_path
from redundancy.rtc.ports import Connector, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.registry import ComponentRegistry, default_registry
from redundancy.rtc.service import ProvidedService, RequiredService
from redundancy.rtc.system_file import (
    DEFAULT_PERIOD_S,
    ComponentSpec,
    ContextKind,
    SystemDescription,
    read_system_file,
)
from redundancy.rtc.transport import (
    InProcessTransport,
    Transport,
    check_link,
    connect,
    connect_service,
    make_transport,
)

C = TypeVar("C", bound=Component)

_KIND_NAMES = {
    "in": "an in-port",
    "out": "an out-port",
    "provided": "a provided service port",
    "required": "a required service port",
}


class System:
    """Components by name, the connectors between them, the execution order and the clock.

    Args:
        name: a label for logs and reports.
        transport: carries data and calls (default: in-process, on this system's clock).
        clock: the system clock (default: a new one at 0 s).
        period_s: default period of the execution contexts, seconds.
        context: default kind of :meth:`execution_context`.
    """

    def __init__(
        self,
        name: str = "system",
        *,
        transport: Transport | None = None,
        clock: Clock | None = None,
        period_s: float = DEFAULT_PERIOD_S,
        context: ContextKind = "stepped",
    ) -> None:
        self.name = name
        self.clock = clock if clock is not None else Clock()
        self.transport = transport if transport is not None else InProcessTransport(self.clock)
        self.period_s = period_s
        self.context: ContextKind = context
        self.connectors: list[Connector[Any]] = []
        self._components: dict[str, Component] = {}
        self._order: list[str] = []

    def __repr__(self) -> str:
        return f"System({self.name!r}, components={list(self._components)})"

    # --- components ---------------------------------------------------------------------

    def add(self, component: C) -> C:
        """Add ``component`` (appended to the execution order) and return it."""
        if component.name in self._components:
            raise WiringError(f"system {self.name!r} already has a component {component.name!r}")
        self._components[component.name] = component
        self._order.append(component.name)
        return component

    def component(self, name: str) -> Component:
        """The component called ``name``."""
        try:
            return self._components[name]
        except KeyError:
            known = ", ".join(self._components) or "none"
            raise WiringError(f"unknown component {name!r} (components: {known})") from None

    def __getitem__(self, name: str) -> Component:
        return self.component(name)

    def __contains__(self, name: object) -> bool:
        return name in self._components

    def __iter__(self) -> Iterator[Component]:
        """The components in execution order."""
        return iter(self.components)

    @property
    def components(self) -> list[Component]:
        """The components in execution order."""
        return [self._components[name] for name in self._order]

    def set_order(self, names: Sequence[str]) -> None:
        """Set the execution order: every component's name exactly once."""
        for name in names:
            self.component(name)
        if sorted(names) != sorted(self._components):
            raise WiringError(
                f"the execution order must list every component once: got {list(names)}, "
                f"components are {list(self._components)}"
            )
        self._order = list(names)

    # --- ports --------------------------------------------------------------------------

    def _port(self, path: str, kind: str, role: str) -> Any:
        try:
            component_name, port_name = split_port_path(path)
        except ValueError as error:
            raise WiringError(str(error)) from None
        component = self.component(component_name)
        found = component.port_kind(port_name)
        if found is None:
            ports = ", ".join(component.port_names()) or "none"
            raise WiringError(
                f"component {component_name!r} ({type(component).__name__}) has no port "
                f"{port_name!r} (ports: {ports})"
            )
        if found != kind:
            raise WiringError(f"{path} is {_KIND_NAMES[found]}: {role} expects {_KIND_NAMES[kind]}")
        ports_of_kind: dict[str, Any] = {
            "in": component.in_ports,
            "out": component.out_ports,
            "provided": component.provided_services,
            "required": component.required_services,
        }
        return ports_of_kind[kind][port_name]

    def out_port(self, path: str, role: str = "the source") -> OutPort[Any]:
        """The out-port at ``'Component.port'``."""
        port: OutPort[Any] = self._port(path, "out", role)
        return port

    def in_port(self, path: str, role: str = "the target") -> InPort[Any]:
        """The in-port at ``'Component.port'``."""
        port: InPort[Any] = self._port(path, "in", role)
        return port

    def provided_service(self, path: str, role: str = "the provider") -> ProvidedService[Any]:
        """The provided service port at ``'Component.port'``."""
        port: ProvidedService[Any] = self._port(path, "provided", role)
        return port

    def required_service(self, path: str, role: str = "the consumer") -> RequiredService[Any]:
        """The required service port at ``'Component.port'``."""
        port: RequiredService[Any] = self._port(path, "required", role)
        return port

    def connect(
        self, source: str, targets: str | Sequence[str], policy: ConnectorPolicy | None = None
    ) -> Connector[Any]:
        """Connect ``'A.out'`` to one or more ``'B.in'`` through the system's transport."""
        target_paths = [targets] if isinstance(targets, str) else list(targets)
        out_port = self.out_port(source)
        in_ports = [self.in_port(path) for path in target_paths]
        connector = connect(out_port, in_ports, policy, self.transport)
        self.connectors.append(connector)
        return connector

    def connect_service(self, consumer: str, provider: str) -> None:
        """Bind the required service port ``consumer`` to the provided one ``provider``."""
        connect_service(
            self.required_service(consumer), self.provided_service(provider), self.transport
        )

    # --- lifecycle and execution ----------------------------------------------------------

    def initialize(self) -> None:
        """Initialize every CREATED component, in execution order."""
        for component in self.components:
            if component.state is ComponentState.CREATED:
                component.initialize()

    def execution_context(
        self, kind: ContextKind | None = None, period_s: float | None = None
    ) -> ExecutionContext:
        """A new execution context over the components in order, on the system clock.

        ``kind`` and ``period_s`` default to the system's (those of its system file).
        """
        kind = kind if kind is not None else self.context
        period = period_s if period_s is not None else self.period_s
        if kind == "realtime":
            return RealTimeExecutionContext(self.components, period, self.clock)
        return SteppedExecutionContext(self.components, period, self.clock)

    def stepped(self, period_s: float | None = None) -> SteppedExecutionContext:
        """A new stepped (simulated-time) execution context."""
        period = period_s if period_s is not None else self.period_s
        return SteppedExecutionContext(self.components, period, self.clock)

    def realtime(self, period_s: float | None = None) -> RealTimeExecutionContext:
        """A new real-time execution context."""
        period = period_s if period_s is not None else self.period_s
        return RealTimeExecutionContext(self.components, period, self.clock)

    # --- from a description ---------------------------------------------------------------

    @classmethod
    def from_description(
        cls, description: SystemDescription, registry: ComponentRegistry | None = None
    ) -> System:
        """Build, connect and initialize the system a parsed system file describes."""
        registry = registry if registry is not None else default_registry
        clock = Clock()
        with at_location(description.transport_location):
            transport = make_transport(description.transport, clock)
        system = cls(
            description.name,
            transport=transport,
            clock=clock,
            period_s=description.period_s,
            context=description.context,
        )
        for spec in description.components:
            system.add(create_component(spec, registry))
        for connection in description.data_connections:
            with at_location(connection.source.location):
                source = system.out_port(str(connection.source), "'from'")
            targets = []
            for ref in connection.targets:
                with at_location(ref.location):
                    target = system.in_port(str(ref), "'to'")
                    check_link(source, target)
                targets.append(target)
            with at_location(connection.location):
                system.connectors.append(connect(source, targets, connection.policy, transport))
        for service in description.service_connections:
            with at_location(service.consumer.location):
                consumer = system.required_service(str(service.consumer), "'consumer'")
            with at_location(service.provider.location):
                provider = system.provided_service(str(service.provider), "'provider'")
            with at_location(service.location):
                connect_service(consumer, provider, transport)
        system.set_order(description.order)
        locations = {spec.name: spec.location for spec in description.components}
        for component in system.components:
            try:
                component.initialize()
            except Exception as error:
                raise SystemFileError(
                    f"component {component.name!r} failed in on_initialize: "
                    f"{type(error).__name__}: {error}",
                    locations[component.name],
                ) from error
        return system


def create_component(spec: ComponentSpec, registry: ComponentRegistry) -> Component:
    """The component of a system file's entry: its registered type created under its name and
    configured with its parameters, one at a time (a bad one is reported at its line).

    Raises :class:`SystemFileError` (with the entry's location) for an unknown type, a
    constructor that fails or a refused parameter."""
    if spec.type_name not in registry:
        known = ", ".join(registry.names()) or "none registered"
        raise SystemFileError(
            f"unknown component type {spec.type_name!r}: expected one of {known}",
            spec.type_location,
        )
    try:
        component = registry.get(spec.type_name)(spec.name)
    except Exception as error:
        raise SystemFileError(
            f"cannot create component {spec.name!r} of type {spec.type_name!r}: "
            f"{type(error).__name__}: {error}",
            spec.location,
        ) from error
    for parameter, value in spec.config.items():
        with at_location(spec.config_locations.get(parameter, spec.location)):
            component.configure({parameter: value})
    return component


@contextmanager
def at_location(location: SourceLocation | None) -> Iterator[None]:
    """Turn a wiring or parameter error into a :class:`SystemFileError` at ``location``."""
    try:
        yield
    except (WiringError, ParameterError) as error:
        raise SystemFileError(str(error), location) from None


def load_system(path: str | Path, registry: ComponentRegistry | None = None) -> System:
    """Read the system file at ``path`` and build its :class:`System` (initialized)."""
    return System.from_description(read_system_file(path), registry)
