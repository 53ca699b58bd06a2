"""rtc: a small, explicit OpenRTM-style component model (no robot knowledge).

* :mod:`~redundancy.rtc.ports` — typed data ports (:class:`OutPort`, :class:`InPort`) holding
  time-stamped :class:`Sample` values, newest-value or fifo buffering.
* :mod:`~redundancy.rtc.service` — service ports (:class:`ProvidedService`,
  :class:`RequiredService`).
* :mod:`~redundancy.rtc.transport` — connectors and the :class:`Transport` protocol; the
  in-process transport is the default.
* :mod:`~redundancy.rtc.component` — the :class:`Component` base class and its lifecycle.
* :mod:`~redundancy.rtc.parameters` — typed configuration :class:`Parameter` descriptors.
* :mod:`~redundancy.rtc.port_declarations` — data ports declared on the class
  (:func:`in_port`, :func:`out_port`).
* :mod:`~redundancy.rtc.registry` — component type names for system files.
* :mod:`~redundancy.rtc.system_file`, :mod:`~redundancy.rtc.system` — the YAML system file
  and the :class:`System` built from it.
* :mod:`~redundancy.rtc.execution` — stepped (simulated time) and real-time contexts.
* :mod:`~redundancy.rtc.jitter` — a seeded model of late, skipped, doubled and overrunning
  cycles, injected into either context.

All times are seconds. See ``docs/rtc.md``.
"""

from redundancy.rtc.clock import Clock, LiveClock
from redundancy.rtc.component import Component, ComponentState, ErrorRecord
from redundancy.rtc.errors import (
    LifecycleError,
    ParameterError,
    RtcError,
    ServiceUnavailable,
    SourceLocation,
    SystemFileError,
    UnknownOperationError,
    WiringError,
)
from redundancy.rtc.execution import (
    ExecutionContext,
    RealTimeExecutionContext,
    SteppedExecutionContext,
)
from redundancy.rtc.jitter import CycleSchedule, JitterModel
from redundancy.rtc.parameters import Parameter
from redundancy.rtc.port_declarations import PortDeclaration, in_port, out_port
from redundancy.rtc.ports import NEWEST, Connector, ConnectorPolicy, InPort, OutPort
from redundancy.rtc.registry import ComponentRegistry, default_registry, register_component
from redundancy.rtc.sample import Sample
from redundancy.rtc.service import ProvidedService, RequiredService, ServiceChannel
from redundancy.rtc.system import System, load_system
from redundancy.rtc.system_file import SystemDescription, parse_system, read_system_file
from redundancy.rtc.timed import TimedDoubleSeq
from redundancy.rtc.transport import (
    InProcessTransport,
    NetworkTransport,
    Transport,
    connect,
    connect_service,
    disconnect,
    register_transport,
)

__all__ = [
    "NEWEST",
    "Clock",
    "Component",
    "ComponentRegistry",
    "ComponentState",
    "Connector",
    "ConnectorPolicy",
    "CycleSchedule",
    "ErrorRecord",
    "ExecutionContext",
    "InPort",
    "InProcessTransport",
    "JitterModel",
    "LifecycleError",
    "LiveClock",
    "NetworkTransport",
    "OutPort",
    "Parameter",
    "ParameterError",
    "PortDeclaration",
    "ProvidedService",
    "RealTimeExecutionContext",
    "RequiredService",
    "RtcError",
    "Sample",
    "ServiceChannel",
    "ServiceUnavailable",
    "SourceLocation",
    "SteppedExecutionContext",
    "System",
    "SystemDescription",
    "SystemFileError",
    "TimedDoubleSeq",
    "Transport",
    "UnknownOperationError",
    "WiringError",
    "connect",
    "connect_service",
    "default_registry",
    "disconnect",
    "in_port",
    "load_system",
    "out_port",
    "parse_system",
    "read_system_file",
    "register_component",
    "register_transport",
]
