"""The DDS transport of the component model (Eclipse Cyclone DDS), ROS 2 compatible.

Importing this package registers two transports for system files:

* ``transport: dds`` — data ports as ROS 2 ``std_msgs/msg/Float64MultiArray`` topics
  ``rt/<namespace>/<component>/<port>`` (the writer's time stamp is not carried);
* ``transport: dds_timed`` — the same topics typed ``redundancy/msg/TimedFloat64MultiArray``
  (``builtin_interfaces/Time stamp`` + the array), which carries it.

Service ports use ``rq/<namespace>/<component>/<port>Request`` and ``rr/…Reply`` topics;
the sample system's ``RedundancyConfig`` calls are typed CDR structs
(:mod:`redundancy.components.config_codec`, registered by importing
:mod:`redundancy.components`). The namespace, domain and
service time-out of a transport made from a system file come from the environment
(:meth:`DdsOptions.from_env`); ``redundancy component`` sets them from its options.

The default Cyclone DDS configuration keeps traffic on 127.0.0.1 with multicast off
(:mod:`.config`). Everything is described in ``docs/dds.md``.

* :class:`DdsTransport`, :class:`DdsOptions` — the transport;
* :func:`build_node` — one component of a system file, wired over DDS;
* :func:`execution_context` — a context that polls the transport (use it on DDS systems);
* :func:`monitor` — in-ports fed by every out-port of a system file (observers);
* :class:`StateAnnouncer`, :func:`wait_for_components` — lifecycle states on the hidden
  ``rt/<ns>/<component>/_state`` topics, and a start barrier on them;
* errors: :class:`ServiceTimeout` (a :class:`~redundancy.rtc.errors.ServiceUnavailable`),
  :class:`MarshalError`, :class:`RemoteServiceError`, :class:`DdsUnavailable`.
"""

from __future__ import annotations

from redundancy.rtc.clock import Clock
from redundancy.rtc.dds.config import SHIPPED_CONFIG, apply_default_config, make_config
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
    MultiArrayDimension,
    MultiArrayLayout,
    Time,
    TimedFloat64MultiArray,
)
from redundancy.rtc.dds.naming import data_topic, reply_topic, request_topic, ros_name
from redundancy.rtc.dds.node import (
    STATE_CODES,
    STATE_PORT,
    StateAnnouncer,
    build_node,
    execution_context,
    monitor,
    wait_for_components,
)
from redundancy.rtc.dds.options import DEFAULT_SERVICE_TIMEOUT_S, DdsOptions
from redundancy.rtc.dds.pubsub import DdsConnector
from redundancy.rtc.dds.request_reply import DdsServiceChannel, dds_channel
from redundancy.rtc.dds.services import (
    CallStatus,
    JsonCodec,
    register_service_codec,
    service_codec,
)
from redundancy.rtc.dds.transport import DdsTransport
from redundancy.rtc.transport import register_transport

__all__ = [
    "DEFAULT_SERVICE_TIMEOUT_S",
    "FLOAT64_MULTI_ARRAY",
    "SHIPPED_CONFIG",
    "STATE_CODES",
    "STATE_PORT",
    "TIMED_FLOAT64_MULTI_ARRAY",
    "TRANSPORT_NAMES",
    "CallStatus",
    "DdsConnector",
    "DdsOptions",
    "DdsServiceChannel",
    "DdsTransport",
    "DdsUnavailable",
    "Float64MultiArray",
    "JsonCodec",
    "MarshalError",
    "MultiArrayDimension",
    "MultiArrayLayout",
    "RemoteServiceError",
    "ServiceTimeout",
    "StateAnnouncer",
    "Time",
    "TimedFloat64MultiArray",
    "apply_default_config",
    "build_node",
    "data_topic",
    "dds_channel",
    "execution_context",
    "make_config",
    "monitor",
    "register_service_codec",
    "reply_topic",
    "request_topic",
    "ros_name",
    "service_codec",
    "wait_for_components",
]

TRANSPORT_NAMES: dict[str, bool] = {"dds": False, "dds_timed": True}
"""The registered transport names and whether each is the timed variant."""


def _plain(clock: Clock) -> DdsTransport:
    return DdsTransport(clock, DdsOptions.from_env(timed=False))


def _timed(clock: Clock) -> DdsTransport:
    return DdsTransport(clock, DdsOptions.from_env(timed=True))


register_transport("dds", _plain)
register_transport("dds_timed", _timed)
