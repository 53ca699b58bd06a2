"""The run log: every value written on every data port of a system, as a rosbag2 MCAP file.

A rosbag2 file in MCAP storage, as ``ros2 bag record -s mcap`` writes it: header profile
``ros2``; one channel per out-port, named by the ROS 2 name of its DDS topic
(``/<namespace>/<component>/<port>``, e.g. ``/RedundancySolutionCore/q_ref_out``; the DDS
topic without ``rt/``, :mod:`redundancy.rtc.dds.naming`); every channel CDR-encoded with a
``ros2msg`` schema and the channel metadata ``offered_qos_profiles`` (the QoS of the DDS
transport's writers, in rosbag2's YAML), so ``rosbags`` (``AnyReader``), ``ros2 bag``, Foxglove
and PlotJuggler open it as it is. An in-port receives exactly what the out-port feeding it
writes (in-process, by reference), so the channel of the out-port is also the record of every
in-port it feeds; the channel's metadata ``readers`` names them.

Port values: the ROS 2 message ``std_msgs/msg/Float64MultiArray``. The message's ``layout`` is
empty; the values are the port's, in port units, in the port's order. Channel metadata
``fields`` lists them (``name [unit]``, comma-separated) from the port layout of
:func:`redundancy.components.ports.port_catalog`. The ``TimedDoubleSeq`` stamp ``tm`` [s] is the
message's ``log_time`` and ``publish_time`` [ns]. A CDR message is the 4-byte encapsulation
header, three ``uint32`` (dimension count 0, ``data_offset`` 0, value count n), 4 bytes of
padding and n little-endian float64: the values start at byte 20, hence::

    from mcap.reader import make_reader; import numpy as np
    q = np.array([np.frombuffer(m.data, "<f8", offset=20) for _, _, m in make_reader(
        open("log.mcap", "rb")).iter_messages(topics=["/RedundancySolutionCore/q_ref_out"])])

Events (a phase of the planner starting, topic ``/<namespace>/Planner/phase``): the ROS 2
message ``std_msgs/msg/String`` whose ``data`` is the event as JSON.

An observer in another process (``redundancy run --distributed``) logs what it receives:
:meth:`McapLog.of_ports` makes the channels from a list of ``Component.port`` names (the
system file's readers in the metadata) and :meth:`McapLog.write` adds one value; its stamp is
then the observer's arrival time (``std_msgs/Float64MultiArray`` carries none).
"""

from __future__ import annotations

import json
import struct
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from redundancy._closing import Closing
from redundancy.components.ports import PortCatalog, port_catalog
from redundancy.model.ports import PortLayout
from redundancy.rtc import OutPort, System, SystemDescription
from redundancy.rtc.dds.naming import data_topic, ros_name

from .mcap_writer import LeanWriter

__all__ = [
    "FLOAT64_MULTIARRAY",
    "OFFERED_QOS_PROFILES",
    "STRING",
    "VALUES_OFFSET",
    "McapLog",
    "decode_string",
    "decode_values",
    "encode_string",
    "encode_values",
    "ros_topic",
]

FLOAT64_MULTIARRAY = "std_msgs/msg/Float64MultiArray"
"""The ROS 2 message type of every port channel."""
STRING = "std_msgs/msg/String"
"""The ROS 2 message type of the event channels (JSON in ``data``)."""
OFFERED_QOS_PROFILES = """\
- history: keep_last
  depth: 1
  reliability: reliable
  durability: transient_local
  deadline:
    sec: 9223372036
    nsec: 854775807
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: automatic
  liveliness_lease_duration:
    sec: 9223372036
    nsec: 854775807
  avoid_ros_namespace_conventions: false
"""
"""Channel metadata ``offered_qos_profiles`` (rosbag2's YAML): the QoS of the DDS transport's
data writers (reliable, transient local, keep last 1; deadline, lifespan and lease infinite)."""

VALUES_OFFSET = 20
"""Byte offset of the first float64 in a port message (see the module documentation)."""

_SEPARATOR = "=" * 80
_SCHEMA_TEXT = f"""\
# Values of one TimedDoubleSeq port, in port units; the stamp is the message's log time.
MultiArrayLayout  layout
float64[]         data
{_SEPARATOR}
MSG: std_msgs/MultiArrayLayout
MultiArrayDimension[] dim
uint32 data_offset
{_SEPARATOR}
MSG: std_msgs/MultiArrayDimension
string label
uint32 size
uint32 stride
"""
_STRING_SCHEMA = "string data\n"
_HEADER = b"\x00\x01\x00\x00"  # CDR, little endian
_STRUCTS: dict[int, struct.Struct] = {}


def ros_topic(namespace: str, component: str, port: str) -> str:
    """The ROS 2 topic name ``/<namespace>/<component>/<port>`` of a port (its DDS topic
    without ``rt/``)."""
    return ros_name(data_topic(namespace, component, port))


def encode_string(text: str) -> bytes:
    """The CDR bytes of a ``std_msgs/msg/String``: header, uint32 length with the NUL, UTF-8
    bytes, NUL."""
    data = text.encode("utf-8") + b"\x00"
    return _HEADER + struct.pack("<I", len(data)) + data


def decode_string(data: bytes) -> str:
    """The text of a message written by :func:`encode_string`."""
    (n,) = struct.unpack_from("<I", data, 4)
    return data[8 : 8 + n - 1].decode("utf-8")


def encode_values(values: tuple[float, ...]) -> bytes:
    """The CDR bytes of a ``Float64MultiArray`` with an empty layout and ``values``."""
    n = len(values)
    packer = _STRUCTS.get(n)
    if packer is None:
        packer = _STRUCTS[n] = struct.Struct(f"<4sIII4x{n}d")
    return packer.pack(_HEADER, 0, 0, n, *values)


def decode_values(data: bytes) -> tuple[float, ...]:
    """The values of a message written by :func:`encode_values`."""
    (n,) = struct.unpack_from("<I", data, 12)
    return struct.unpack_from(f"<{n}d", data, VALUES_OFFSET)


def _ns(seconds: float) -> int:
    return max(0, round(seconds * 1e9))


class _Channel:
    __slots__ = ("id", "port", "seen")

    def __init__(self, channel_id: int, port: OutPort[Any] | None) -> None:
        self.id = channel_id
        self.port = port
        self.seen = port.write_count if port is not None else 0


class McapLog(Closing):
    """Writes a system's port values to an MCAP file; call it after every step.

    Args:
        path: the ``.mcap`` file (its folder is created).
        system: the system whose out-ports are logged (every out-port carrying
            ``TimedDoubleSeq``-like values: objects with ``tm`` and ``data``).
        catalog: port layouts for the ``fields`` metadata (default: the SmartPal5 catalog;
            a port it does not know gets no ``fields``).
        metadata: written once as the MCAP metadata record ``"run"``.
        layouts: layouts of ports the catalog does not know, by ``'Component.port'``.
        namespace: the DDS namespace of the topic names (empty: none).

    Calling the log (``log(now)``, an execution context's step listener) writes, for every
    out-port written since the previous call, its newest sample. A port written twice within
    one step is logged once, with its later value.
    """

    def __init__(
        self,
        path: str | Path,
        system: System | None,
        *,
        catalog: PortCatalog | None = None,
        metadata: Mapping[str, str] | None = None,
        layouts: Mapping[str, PortLayout] | None = None,
        namespace: str = "",
    ) -> None:
        self.path = Path(path)
        self.namespace = namespace
        ros_topic(namespace, "C", "p")  # an invalid namespace fails here, before any file
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._stream: IO[bytes] = self.path.open("wb")
        self._writer = LeanWriter(self._stream, profile="ros2", library="redundancy")
        if metadata:
            self._writer.add_metadata("run", dict(metadata))
        self._catalog = catalog if catalog is not None else port_catalog()
        self._layouts = dict(layouts or {})
        self._schema = self._writer.register_schema(
            FLOAT64_MULTIARRAY, "ros2msg", _SCHEMA_TEXT.encode("utf-8")
        )
        self._channels: list[_Channel] = []
        self._by_path: dict[str, _Channel] = {}
        self.topics: list[str] = []
        self._event_channels: dict[str, int] = {}
        self._string_schema = 0
        self.messages = 0
        self._closed = False
        if system is None:
            return
        readers = _readers(system)
        for component in system.components:
            for port in component.out_ports.values():
                self._channel(
                    component.name,
                    port.name,
                    readers.get(port.full_name, []),
                    (component.name, type(component).__name__),
                    port,
                )

    @classmethod
    def of_ports(
        cls,
        path: str | Path,
        ports: Sequence[str],
        description: SystemDescription,
        *,
        types: Mapping[str, str] | None = None,
        catalog: PortCatalog | None = None,
        metadata: Mapping[str, str] | None = None,
        layouts: Mapping[str, PortLayout] | None = None,
        namespace: str = "",
    ) -> McapLog:
        """A log of the out-ports ``ports`` (``'Component.port'``) of the system file
        ``description``, fed by :meth:`write` (an observer in another process).

        ``types`` gives the component type by name (for the catalog's layouts; default: the
        file's)."""
        log = cls(
            path, None, catalog=catalog, metadata=metadata, layouts=layouts, namespace=namespace
        )
        kinds = {spec.name: spec.type_name for spec in description.components}
        kinds.update(types or {})
        readers: dict[str, list[str]] = {}
        for connection in description.data_connections:
            readers.setdefault(str(connection.source), []).extend(
                str(t) for t in connection.targets
            )
        for path_name in ports:
            component, _, port = path_name.partition(".")
            lookup = (component, kinds.get(component, component))
            log._channel(component, port, readers.get(path_name, []), lookup, None)
        return log

    def _channel(
        self,
        component: str,
        port_name: str,
        readers: Sequence[str],
        lookup: tuple[str, str],
        port: OutPort[Any] | None,
    ) -> None:
        topic = ros_topic(self.namespace, component, port_name)
        info = {
            "component": component,
            "port": port_name,
            "readers": ", ".join(readers),
            "offered_qos_profiles": OFFERED_QOS_PROFILES,
        }
        layout = self._layouts.get(f"{component}.{port_name}")
        fields = (
            ", ".join(f"{name} [{unit}]" for name, unit in layout.items())
            if layout is not None
            else _fields(self._catalog, *lookup, port_name)
        )
        if fields:
            info["fields"] = fields
        channel_id = self._writer.register_channel(topic, "cdr", self._schema, info)
        channel = _Channel(channel_id, port)
        self._channels.append(channel)
        self._by_path[f"{component}.{port_name}"] = channel
        self.topics.append(topic)

    def write(self, port: str, stamp_s: float, values: Sequence[float]) -> None:
        """Log ``values`` of the out-port ``'Component.port'`` at ``stamp_s`` [s] (a channel of
        :meth:`of_ports`)."""
        channel = self._by_path[port]
        stamp = _ns(stamp_s)
        self._writer.add_values(channel.id, stamp, tuple(values))
        self.messages += 1

    def __call__(self, now: float) -> None:
        """Log every out-port written since the last call (``now`` [s] is not used: each
        message carries its own stamp)."""
        batch: list[tuple[int, int, tuple[float, ...]]] = []
        for channel in self._channels:
            port = channel.port
            if port is None or port.write_count == channel.seen:
                continue
            channel.seen = port.write_count
            value = port.last_value  # port.last's, without making the sample
            if value is None:
                continue
            stamp = port.last_stamp
            batch.append((channel.id, round(stamp * 1e9) if stamp > 0.0 else 0, value.data))
        self._writer.add_values_batch(batch)
        self.messages += len(batch)

    def event(self, component: str, name: str, payload: Mapping[str, Any], now: float) -> None:
        """Write ``payload`` as JSON in a ``std_msgs/msg/String`` on the topic
        ``/<namespace>/<component>/<name>`` at time ``now`` [s] (channel made on first use)."""
        key = f"{component}/{name}"
        channel_id = self._event_channels.get(key)
        if channel_id is None:
            if not self._string_schema:
                self._string_schema = self._writer.register_schema(
                    STRING, "ros2msg", _STRING_SCHEMA.encode("utf-8")
                )
            topic = ros_topic(self.namespace, component, name)
            info = {"component": component, "offered_qos_profiles": OFFERED_QOS_PROFILES}
            channel_id = self._writer.register_channel(topic, "cdr", self._string_schema, info)
            self._event_channels[key] = channel_id
            self.topics.append(topic)
        data = encode_string(json.dumps(dict(payload)))
        self._writer.add_message(channel_id, _ns(now), data, _ns(now))
        self.messages += 1

    def close(self) -> None:
        """Finish the file (summary and index); further calls do nothing."""
        if not self._closed:
            self._closed = True
            self._writer.finish()
            self._stream.close()


def _readers(system: System) -> dict[str, list[str]]:
    """``'Component.out_port'`` → the in-ports its connectors feed."""
    found: dict[str, list[str]] = {}
    for component in system.components:
        for port in component.out_ports.values():
            found[port.full_name] = [
                target.full_name for connector in port.connectors for target in connector.targets
            ]
    return found


def _fields(catalog: PortCatalog, *lookup: str) -> str:
    port = lookup[-1]
    for component in lookup[:-1]:
        try:
            layout = catalog.layout(component, port)
        except KeyError:
            continue
        return ", ".join(f"{name} [{unit}]" for name, unit in layout.items())
    return ""
