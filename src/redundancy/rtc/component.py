"""The component: named ports, configuration parameters and the OpenRTM lifecycle.

States and transitions: the methods drive them, subclasses override the ``on_*``
callbacks (which do nothing by default)::

    state      method         callback           next state (if the callback raises)
    CREATED    initialize()   on_initialize()    INACTIVE   (exception propagates)
    INACTIVE   activate()     on_activated()     ACTIVE     (ERROR)
    ACTIVE     execute(now)   on_execute(now)    ACTIVE     (ERROR)
    ACTIVE     deactivate()   on_deactivated()   INACTIVE   (ERROR)
    ERROR      execute(now)   on_error(now)      ERROR      (ERROR, reported once)
    ERROR      reset()        on_reset()         INACTIVE   (ERROR)

A component that fails does not take the system down: the exception is logged, recorded in
:attr:`Component.last_error` (text and traceback) and the component enters ERROR, where the
execution context calls ``on_error(now)`` on every cycle instead of ``on_execute`` (as
OpenRTM does) until :meth:`Component.reset` succeeds. An exception in ``on_initialize`` is a
construction failure and propagates.

Data ports are declared on the class (``q_cur_in = in_port(TimedDoubleSeq)``, see
:mod:`~redundancy.rtc.port_declarations`; the constructor makes them), service ports and
ports named at run time in ``__init__`` (after ``super().__init__(name)``), so a system can
connect them before ``on_initialize`` runs. The constructor of a component
type used from a system file is called as ``cls(name)``.
"""

from __future__ import annotations

import enum
import logging
import traceback
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from redundancy.rtc.errors import LifecycleError, ParameterError
from redundancy.rtc.naming import check_name
from redundancy.rtc.parameters import Parameter, parameters_of
from redundancy.rtc.port_declarations import ports_of
from redundancy.rtc.ports import NEWEST, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.service import ProvidedService, RequiredService

T = TypeVar("T")
InterfaceT = TypeVar("InterfaceT")

logger = logging.getLogger("redundancy.rtc")


class ComponentState(enum.Enum):
    """Lifecycle state of a component."""

    CREATED = "created"
    INACTIVE = "inactive"
    ACTIVE = "active"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class ErrorRecord:
    """Why a component entered ERROR.

    Attributes:
        callback: the callback that raised (``"on_execute"``, ``"on_activated"``, …).
        time: the system time ``now`` of the failing cycle, seconds (``None`` outside a cycle).
        message: ``"ExceptionType: text"``.
        traceback: the formatted traceback.
    """

    callback: str
    time: float | None
    message: str
    traceback: str


class Component:
    """Base class of every component. See the module documentation for the lifecycle."""

    def __init__(self, name: str) -> None:
        self.name = check_name("component", name)
        self.state = ComponentState.CREATED
        self.last_error: ErrorRecord | None = None
        self.error_count = 0
        """How many times the component entered ERROR."""
        self.logger = logger.getChild(name)
        self._in_ports: dict[str, InPort[Any]] = {}
        self._out_ports: dict[str, OutPort[Any]] = {}
        self._provided: dict[str, ProvidedService[Any]] = {}
        self._required: dict[str, RequiredService[Any]] = {}
        self._on_error_failed = False
        for declaration in ports_of(type(self)):
            self._add_port(declaration.make(declaration.name, self.name))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.state.name})"

    # --- declarations -------------------------------------------------------------------

    def _check_free(self, name: str) -> None:
        if name in self.port_names():
            raise ValueError(f"component {self.name!r} already has a port named {name!r}")

    def _add_port(self, port: InPort[Any] | OutPort[Any]) -> None:
        """Register a class-declared data port and make it the attribute of its name."""
        self._check_free(port.name)
        ports: dict[str, Any] = self._in_ports if isinstance(port, InPort) else self._out_ports
        ports[port.name] = port
        setattr(self, port.name, port)

    def add_in_port(
        self, name: str, value_type: type[T], policy: ConnectorPolicy = NEWEST
    ) -> InPort[T]:
        """Declare a data in-port carrying ``value_type``; ``policy`` is its default buffering
        (for a port whose name is known only at run time; else :func:`in_port` on the class)."""
        self._check_free(name)
        port = InPort(name, value_type, self.name, policy)
        self._in_ports[name] = port
        return port

    def add_out_port(self, name: str, value_type: type[T]) -> OutPort[T]:
        """Declare a data out-port carrying ``value_type`` (for a port whose name is known only
        at run time; else :func:`out_port` on the class)."""
        self._check_free(name)
        port = OutPort(name, value_type, self.name)
        self._out_ports[name] = port
        return port

    def add_provided_service(
        self, name: str, interface: str, implementation: InterfaceT
    ) -> ProvidedService[InterfaceT]:
        """Declare a provided service port: ``implementation``'s methods are the operations."""
        self._check_free(name)
        port = ProvidedService(name, interface, implementation, self.name)
        self._provided[name] = port
        return port

    def add_required_service(self, name: str, interface: str) -> RequiredService[Any]:
        """Declare a required (consumer) service port of ``interface``.

        Annotate the attribute to type the proxy:
        ``self.to_redundancy: RequiredService[RedundancyConfig] = self.add_required_service(…)``.
        """
        self._check_free(name)
        port: RequiredService[Any] = RequiredService(name, interface, self.name)
        self._required[name] = port
        return port

    # --- look-up ------------------------------------------------------------------------

    @property
    def in_ports(self) -> Mapping[str, InPort[Any]]:
        """The data in-ports, by name, in declaration order."""
        return self._in_ports

    @property
    def refused_samples(self) -> dict[str, int]:
        """Samples each in-port refused so far (its guard, or the transport before decoding:
        :mod:`redundancy.rtc.guard`), by port name."""
        return {name: port.refused for name, port in self._in_ports.items()}

    @property
    def out_ports(self) -> Mapping[str, OutPort[Any]]:
        """The data out-ports, by name, in declaration order."""
        return self._out_ports

    @property
    def provided_services(self) -> Mapping[str, ProvidedService[Any]]:
        """The provided service ports, by name."""
        return self._provided

    @property
    def required_services(self) -> Mapping[str, RequiredService[Any]]:
        """The required (consumer) service ports, by name."""
        return self._required

    def port_names(self) -> list[str]:
        """Names of every port and service port."""
        return [*self._in_ports, *self._out_ports, *self._provided, *self._required]

    def port_kind(self, name: str) -> str | None:
        """``"in"``, ``"out"``, ``"provided"`` or ``"required"``; ``None`` if no such port."""
        for kind, ports in (
            ("in", self._in_ports),
            ("out", self._out_ports),
            ("provided", self._provided),
            ("required", self._required),
        ):
            if name in ports:
                return kind
        return None

    # --- configuration ------------------------------------------------------------------

    @classmethod
    def parameters(cls) -> dict[str, Parameter[Any]]:
        """The declared configuration parameters, by name."""
        return parameters_of(cls)

    @property
    def config(self) -> dict[str, Any]:
        """The current value of every parameter, by name."""
        return {name: getattr(self, name) for name in self.parameters()}

    def configure(self, values: Mapping[str, object]) -> None:
        """Set parameters by name; all are checked before any is set.

        Raises:
            ParameterError: an unknown name or a value of the wrong type.
        """
        declared = self.parameters()
        checked: dict[str, object] = {}
        for name, value in values.items():
            if name not in declared:
                known = ", ".join(declared) or "none"
                raise ParameterError(
                    f"{type(self).__name__} has no parameter {name!r} (parameters: {known})"
                )
            checked[name] = declared[name].check(value)
        for name, value in checked.items():
            setattr(self, name, value)

    # --- lifecycle callbacks (override these) -------------------------------------------

    def on_initialize(self) -> None:
        """Once, CREATED → INACTIVE, after configuration and connection."""

    def on_activated(self) -> None:
        """INACTIVE → ACTIVE."""

    def on_execute(self, now: float) -> None:
        """Every cycle while ACTIVE; ``now`` is the system time, seconds."""

    def on_deactivated(self) -> None:
        """ACTIVE → INACTIVE."""

    def on_error(self, now: float) -> None:
        """Every cycle while in ERROR (first at the failing cycle); ``now`` in seconds."""

    def on_reset(self) -> None:
        """ERROR → INACTIVE: bring the component back to a clean inactive state."""

    # --- lifecycle transitions ----------------------------------------------------------

    def _require(self, action: str, *allowed: ComponentState) -> None:
        if self.state not in allowed:
            expected = " or ".join(s.name for s in allowed)
            raise LifecycleError(
                f"cannot {action} component {self.name!r} in state {self.state.name}: "
                f"expected {expected}"
            )

    def _fail(self, callback: str, now: float | None, error: BaseException) -> None:
        self.last_error = ErrorRecord(
            callback=callback,
            time=now,
            message=f"{type(error).__name__}: {error}",
            traceback="".join(traceback.format_exception(error)),
        )
        self.error_count += 1
        self.state = ComponentState.ERROR
        self._on_error_failed = False
        when = f" at t={now:.6f} s" if now is not None else ""
        self.logger.error(
            "component %r failed in %s%s and entered ERROR: %s",
            self.name,
            callback,
            when,
            self.last_error.message,
            exc_info=error,
        )

    def initialize(self) -> None:
        """CREATED → INACTIVE via ``on_initialize`` (an exception propagates; state unchanged)."""
        self._require("initialize", ComponentState.CREATED)
        self.on_initialize()
        self.state = ComponentState.INACTIVE

    def _transition(
        self, method: str, source: ComponentState, callback: str, target: ComponentState
    ) -> None:
        """``source`` → ``target`` via the callback named ``callback``; a callback that raises
        moves the component to ERROR (recorded) instead."""
        self._require(method, source)
        try:
            getattr(self, callback)()
        except Exception as error:
            self._fail(callback, None, error)
            return
        self.state = target

    def activate(self) -> None:
        """INACTIVE → ACTIVE via ``on_activated`` (ERROR if it raises)."""
        self._transition("activate", ComponentState.INACTIVE, "on_activated", ComponentState.ACTIVE)

    def deactivate(self) -> None:
        """ACTIVE → INACTIVE via ``on_deactivated`` (ERROR if it raises)."""
        self._transition(
            "deactivate", ComponentState.ACTIVE, "on_deactivated", ComponentState.INACTIVE
        )

    def execute(self, now: float) -> None:
        """One cycle at time ``now`` (seconds): ``on_execute`` if ACTIVE, ``on_error`` if ERROR.

        Never raises: a failure moves the component to ERROR and is recorded.
        """
        if self.state is ComponentState.ACTIVE:
            try:
                self.on_execute(now)
            except Exception as error:
                self._fail("on_execute", now, error)
            else:
                return
        if self.state is ComponentState.ERROR:
            try:
                self.on_error(now)
            except Exception:
                if not self._on_error_failed:  # report once per error episode, not per cycle
                    self._on_error_failed = True
                    self.logger.exception("component %r failed in on_error", self.name)

    def reset(self) -> None:
        """ERROR → INACTIVE via ``on_reset`` (stays in ERROR, with a new record, if it raises)."""
        self._transition("reset", ComponentState.ERROR, "on_reset", ComponentState.INACTIVE)
