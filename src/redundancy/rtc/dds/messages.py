"""The DDS types of data ports, and how port values map to them.

Two wire types, chosen per transport (``transport: dds`` or ``transport: dds_timed``):

* ``std_msgs::msg::dds_::Float64MultiArray_`` — ROS 2's ``std_msgs/msg/Float64MultiArray``
  (the type OpenRTM-aist 2.0's ROS 2 transport maps ``TimedDoubleSeq`` to), so ``ros2 topic
  echo`` and OpenRTM-aist 2.0 components can subscribe. It has no time stamp: the writer's
  stamp is **lost**, the reader stamps the value with its arrival time.
* ``redundancy::msg::dds_::TimedFloat64MultiArray_`` — the same with a
  ``builtin_interfaces/Time stamp`` first (ROS 2 definition in ``docs/dds.md``), which carries
  the writer's stamp to the nanosecond.

Both are plain CDR (XCDR1, little-endian) "final" structs, as ROS 2 writes them.

Values (:func:`value_codec` picks the codec from the port's value type):

=====================  ==========================================================  ============
port value type        ``data`` / ``layout``                                       stamp sent
=====================  ==========================================================  ============
``TimedDoubleSeq``     ``data`` = ``value.data``; ``layout`` empty                  ``value.tm``
``float``, ``int``     one element; ``layout`` empty                                write stamp
``tuple``, ``list``    the elements; ``layout`` empty                               write stamp
``numpy.ndarray``      flattened row-major; ``layout.dim`` = shape, strides (ROS)   write stamp
``object`` (any)       received as ``TimedDoubleSeq``                               —
=====================  ==========================================================  ============

On the reading side the value is rebuilt in the port's type; a ``TimedDoubleSeq`` gets
``tm`` = the carried stamp (timed variant) or the arrival time (plain variant).

This module does not use ``from __future__ import annotations``: Cyclone DDS reads the field
annotations of the IDL classes at run time.
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import int32, uint32

from redundancy.rtc.timed import TimedDoubleSeq

if TYPE_CHECKING:
    Doubles = list[float]
    Dimensions = list["MultiArrayDimension"]
else:
    from cyclonedds.idl.types import float64, sequence

    Doubles = sequence[float64]

__all__ = [
    "FLOAT64_MULTI_ARRAY",
    "TIMED_FLOAT64_MULTI_ARRAY",
    "Float64MultiArray",
    "MultiArrayDimension",
    "MultiArrayLayout",
    "Time",
    "TimedFloat64MultiArray",
    "ValueCodec",
    "from_time",
    "to_time",
    "value_codec",
]

FLOAT64_MULTI_ARRAY = "std_msgs::msg::dds_::Float64MultiArray_"
TIMED_FLOAT64_MULTI_ARRAY = "redundancy::msg::dds_::TimedFloat64MultiArray_"


@dataclass
class MultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    """``std_msgs/msg/MultiArrayDimension``: one dimension of a multi-array."""

    label: str = ""
    size: uint32 = 0
    stride: uint32 = 0


if not TYPE_CHECKING:
    Dimensions = sequence[MultiArrayDimension]


@dataclass
class MultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    """``std_msgs/msg/MultiArrayLayout``: the dimensions and the offset of the first value."""

    dim: Dimensions = field(default_factory=list)
    data_offset: uint32 = 0


@dataclass
class Float64MultiArray(IdlStruct, typename=FLOAT64_MULTI_ARRAY):
    """``std_msgs/msg/Float64MultiArray``: a layout and doubles."""

    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: Doubles = field(default_factory=list)


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    """``builtin_interfaces/msg/Time``: ``sec`` + ``nanosec`` · 1e-9 s, nanosec in [0, 1e9)."""

    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class TimedFloat64MultiArray(IdlStruct, typename=TIMED_FLOAT64_MULTI_ARRAY):
    """The timed variant: a stamp, then the fields of ``Float64MultiArray``."""

    stamp: Time = field(default_factory=Time)
    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: Doubles = field(default_factory=list)


_NS = 1_000_000_000
_INT32 = 2**31


def to_time(seconds: float) -> Time:
    """Seconds → ``builtin_interfaces/Time`` (rounded to the nanosecond; −1.7 s is
    ``{sec: -2, nanosec: 300000000}``).

    Raises:
        ValueError: not finite, or beyond the int32 range of ``sec``.
    """
    if not math.isfinite(seconds):
        raise ValueError(f"cannot send a non-finite time stamp {seconds!r}")
    sec = math.floor(seconds)
    nanosec = round((seconds - sec) * _NS)
    if nanosec >= _NS:
        sec, nanosec = sec + 1, nanosec - _NS
    if not -_INT32 <= sec < _INT32:
        raise ValueError(f"time stamp {seconds!r} s is beyond builtin_interfaces/Time's range")
    return Time(int(sec), int(nanosec))


def from_time(time: Time) -> float:
    """``builtin_interfaces/Time`` → seconds."""
    return time.sec + time.nanosec / _NS


Encoder = Callable[[Any, float], tuple[list[float], MultiArrayLayout, float]]
"""(value, write stamp) → (data, layout, stamp to send)."""
Decoder = Callable[[list[float], MultiArrayLayout, float], Any]
"""(data, layout, stamp) → value in the port's type."""


@dataclass(frozen=True)
class ValueCodec:
    """How values of one port type become message fields and back."""

    type_name: str
    encode: Encoder
    decode: Decoder

    def to_message(self, value: Any, stamp: float, timed: bool) -> IdlStruct:
        """The message carrying ``value`` written with ``stamp`` [s]."""
        data, layout, sent = self.encode(value, stamp)
        if timed:
            return TimedFloat64MultiArray(to_time(sent), layout, data)
        return Float64MultiArray(layout, data)

    def from_message(self, message: Any, received: float) -> tuple[Any, float]:
        """``(value, stamp)`` of a received message; without a stamp it is ``received``."""
        if isinstance(message, TimedFloat64MultiArray):
            stamp = from_time(message.stamp)
        else:
            stamp = received
        data = list(message.data)
        offset = int(message.layout.data_offset)
        if offset:
            data = data[offset:]
        return self.decode(data, message.layout, stamp), stamp


_EMPTY = MultiArrayLayout()


def _doubles(value: Any) -> list[float]:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != 1:
        raise ValueError(f"expected a 1-D sequence of numbers, got shape {array.shape}")
    values: list[float] = array.tolist()
    return values


def _encode_timed(value: Any, stamp: float) -> tuple[list[float], MultiArrayLayout, float]:
    if isinstance(value, TimedDoubleSeq):
        return list(value.data), _EMPTY, value.tm
    return _doubles(value), _EMPTY, stamp


def _decode_timed(data: list[float], layout: MultiArrayLayout, stamp: float) -> TimedDoubleSeq:
    return TimedDoubleSeq(stamp, data)


def _encode_scalar(value: Any, stamp: float) -> tuple[list[float], MultiArrayLayout, float]:
    return [float(value)], _EMPTY, stamp


def _one(data: list[float]) -> float:
    if len(data) != 1:
        raise ValueError(f"expected one value, got {len(data)}")
    return data[0]


def _encode_sequence(value: Any, stamp: float) -> tuple[list[float], MultiArrayLayout, float]:
    return _doubles(value), _EMPTY, stamp


def _encode_array(value: Any, stamp: float) -> tuple[list[float], MultiArrayLayout, float]:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim <= 1:
        return array.reshape(-1).tolist(), _EMPTY, stamp
    dims = []
    stride = int(array.size)
    for size in array.shape:
        dims.append(MultiArrayDimension("", int(size), stride))
        stride //= max(int(size), 1)
    return array.reshape(-1).tolist(), MultiArrayLayout(dims, 0), stamp


def _decode_array(
    data: list[float], layout: MultiArrayLayout, stamp: float
) -> np.ndarray[Any, Any]:
    array = np.asarray(data, dtype=np.float64)
    if len(layout.dim) > 1:
        array = array.reshape([int(d.size) for d in layout.dim])
    return array


_CODECS: dict[object, ValueCodec] = {
    TimedDoubleSeq: ValueCodec("TimedDoubleSeq", _encode_timed, _decode_timed),
    object: ValueCodec("TimedDoubleSeq", _encode_timed, _decode_timed),
    float: ValueCodec("float", _encode_scalar, lambda d, _l, _s: float(_one(d))),
    int: ValueCodec("int", _encode_scalar, lambda d, _l, _s: round(_one(d))),
    tuple: ValueCodec("tuple", _encode_sequence, lambda d, _l, _s: tuple(d)),
    list: ValueCodec("list", _encode_sequence, lambda d, _l, _s: list(d)),
    np.ndarray: ValueCodec("ndarray", _encode_array, _decode_array),
}


def value_codec(value_type: object) -> ValueCodec | None:
    """The codec of a port value type (see the module's table), ``None`` if it has none."""
    return _CODECS.get(value_type)


def carried_types() -> Sequence[str]:
    """Names of the port value types the DDS transport carries."""
    return ["TimedDoubleSeq", "float", "int", "tuple", "list", "numpy.ndarray", "object"]
