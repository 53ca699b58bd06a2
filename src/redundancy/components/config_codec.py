"""The ``RedundancyConfig`` service over DDS: typed CDR request and reply structs and their codec
(:class:`RedundancyConfigCodec`), registered with the DDS transport
(:func:`redundancy.rtc.dds.register_service_codec`) when this module is imported — which
importing :mod:`redundancy.components` does. The framework's :mod:`redundancy.rtc.dds.services`
knows no interface; this is the sample system's.

``RedundancyConfig`` (the interface of ``toRedundancy``, ``/work/shared/spec``'s
``RedundancyConfig.idl``) has typed CDR structs, so its IDL types cross exactly:

* ``redundancy::srv::dds_::RedundancyConfig_Request_``: ``guid``, ``seq``, ``operation`` (the
  IDL name: ``selectMode`` …), then **every** argument of every operation —
  ``mode`` (int16), ``type`` (enum ``Redundancy::RightLeft``), ``isHoldOtherArm`` (boolean),
  ``redundancy`` (``Redundancy::RedundantAxesMask``), ``offset`` (``HgMatrix``,
  ``double[3][4]``), ``limit`` (``Redundancy::RedundantLimit``). The operation's own arguments
  are set; the others keep neutral values (0, ``RIGHT``, false, all-false mask, zeros) that the
  provider ignores. Last come ``named`` (boolean) and ``axes`` (a sequence of
  ``Redundancy::NamedAxis {string name; boolean used; LimitValue limit;}``, at most
  :data:`MAX_NAMED_AXES`): the **named forms** every robot's service takes —
  ``selectRedundancy({axis: bool})`` and ``setRedundantAxesLimit({axis: (lower, upper)})`` in
  port units — travel with ``named`` true and one entry per axis (``used`` for the mask, ``limit``
  for the ranges), the IDL structure of SmartPal5 then left neutral.
* ``redundancy::srv::dds_::RedundancyConfig_Response_``: ``guid``, ``seq``, ``status`` (int32,
  :class:`CallStatus`), ``error`` (string, why when status ≠ 0) and ``result``
  (``Redundancy::ReturnID``).

No ``from __future__ import annotations`` here: Cyclone DDS reads the field annotations.
"""

import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from cyclonedds.idl import IdlEnum, IdlStruct
from cyclonedds.idl.types import float64, int16, int32, int64, uint64

from redundancy.core.types import (
    IDL_FIELDS,
    LimitValue,
    RedundantAxesMask,
    RedundantLimit,
    ReturnID,
    RightLeft,
)
from redundancy.rtc.dds.errors import MarshalError
from redundancy.rtc.dds.services import Call, CallStatus, register_service_codec
from redundancy.rtc.errors import UnknownOperationError

if TYPE_CHECKING:
    HgMatrix = list[list[float]]
else:
    from cyclonedds.idl.types import array

    HgMatrix = array[array[float64, 4], 3]

__all__ = [
    "MAX_AXIS_NAME",
    "MAX_NAMED_AXES",
    "REDUNDANCY_CONFIG",
    "LimitValueIdl",
    "NamedAxisIdl",
    "RedundancyConfigCodec",
    "RedundancyConfigReply",
    "RedundancyConfigRequest",
    "RedundantAxesMaskIdl",
    "RedundantLimitIdl",
    "ReturnIDIdl",
    "RightLeftIdl",
]

REDUNDANCY_CONFIG = "RedundancyConfig"
"""The interface name of the core's service port ``toRedundancy``."""


# --------------------------------------------------------------------- IDL types (spec)
class RightLeftIdl(IdlEnum, typename="Redundancy::RightLeft"):
    """IDL ``enum RightLeft { RIGHT, LEFT, DUAL }``."""

    RIGHT = 0
    LEFT = 1
    DUAL = 2


@dataclass
class ReturnIDIdl(IdlStruct, typename="Redundancy::ReturnID"):
    """IDL ``struct ReturnID { long id; string comment; }``."""

    id: int32 = 0
    comment: str = ""


@dataclass
class RedundantAxesMaskIdl(IdlStruct, typename="Redundancy::RedundantAxesMask"):
    """IDL ``struct RedundantAxesMask`` (eight booleans)."""

    rightElbow: bool = False
    leftElbow: bool = False
    lumbarRx: bool = False
    lumbarRy: bool = False
    lumbarRz: bool = False
    vehicleX: bool = False
    vehicleY: bool = False
    vehicleTheta: bool = False


@dataclass
class LimitValueIdl(IdlStruct, typename="Redundancy::LimitValue"):
    """IDL ``struct LimitValue { double upper; double lower; }``."""

    upper: float64 = 0.0
    lower: float64 = 0.0


@dataclass
class RedundantLimitIdl(IdlStruct, typename="Redundancy::RedundantLimit"):
    """IDL ``struct RedundantLimit`` (a ``LimitValue`` per redundant axis)."""

    rightElbow: LimitValueIdl = field(default_factory=LimitValueIdl)
    leftElbow: LimitValueIdl = field(default_factory=LimitValueIdl)
    lumbarRx: LimitValueIdl = field(default_factory=LimitValueIdl)
    lumbarRy: LimitValueIdl = field(default_factory=LimitValueIdl)
    lumbarRz: LimitValueIdl = field(default_factory=LimitValueIdl)
    vehicleX: LimitValueIdl = field(default_factory=LimitValueIdl)
    vehicleY: LimitValueIdl = field(default_factory=LimitValueIdl)
    vehicleTheta: LimitValueIdl = field(default_factory=LimitValueIdl)


@dataclass
class NamedAxisIdl(IdlStruct, typename="Redundancy::NamedAxis"):
    """One axis of a named form: its name (``robot.redundant_names``), whether it is used
    (``selectRedundancy``) and its range in port units (``setRedundantAxesLimit``)."""

    name: str = ""
    used: bool = False
    limit: LimitValueIdl = field(default_factory=LimitValueIdl)


if TYPE_CHECKING:
    NamedAxes = list[NamedAxisIdl]
else:
    from cyclonedds.idl.types import sequence

    NamedAxes = sequence[NamedAxisIdl]

MAX_NAMED_AXES = 64
"""Most entries of a named form a request may carry (a robot has a handful of redundant axes)."""
MAX_AXIS_NAME = 128
"""Longest axis name a request may carry [characters]."""


def _zero_matrix() -> list[list[float]]:
    return [[0.0] * 4 for _ in range(3)]


@dataclass
class RedundancyConfigRequest(
    IdlStruct, typename="redundancy::srv::dds_::RedundancyConfig_Request_"
):
    """A ``RedundancyConfig`` call: header, operation, every operation's arguments."""

    guid: uint64 = 0
    seq: int64 = 0
    operation: str = ""
    mode: int16 = 0
    type: RightLeftIdl = RightLeftIdl.RIGHT
    isHoldOtherArm: bool = False
    redundancy: RedundantAxesMaskIdl = field(default_factory=RedundantAxesMaskIdl)
    offset: HgMatrix = field(default_factory=_zero_matrix)
    limit: RedundantLimitIdl = field(default_factory=RedundantLimitIdl)
    named: bool = False
    axes: "NamedAxes" = field(default_factory=list)


@dataclass
class RedundancyConfigReply(
    IdlStruct, typename="redundancy::srv::dds_::RedundancyConfig_Response_"
):
    """A ``RedundancyConfig`` reply: header, status, error text, ``ReturnID``."""

    guid: uint64 = 0
    seq: int64 = 0
    status: int32 = 0
    error: str = ""
    result: ReturnIDIdl = field(default_factory=ReturnIDIdl)


_OPERATIONS: dict[str, tuple[str, ...]] = {
    "resetOriginalFrame": (),
    "selectMode": ("mode", "type", "isHoldOtherArm"),
    "selectRedundancy": ("redundancy",),
    "setControlPointOffset": ("type", "offset"),
    "setRedundantAxesLimit": ("limit",),
}
"""IDL operations of ``RedundancyConfig`` and their parameters (spec §2)."""

_IDL_OF: dict[str, str] = {
    "reset_original_frame": "resetOriginalFrame",
    "select_mode": "selectMode",
    "select_redundancy": "selectRedundancy",
    "set_control_point_offset": "setControlPointOffset",
    "set_redundant_axes_limit": "setRedundantAxesLimit",
    **{name: name for name in _OPERATIONS},
}
_PYTHON_OF: dict[str, tuple[str, ...]] = {idl: (py,) for py, idl in _IDL_OF.items() if py != idl}
_PARAM_ALIASES = {"is_hold_other_arm": "isHoldOtherArm"}


def _bind(operation: str, args: Sequence[Any], kwargs: Mapping[str, Any]) -> dict[str, Any]:
    params = _OPERATIONS[operation]
    if len(args) > len(params):
        raise MarshalError(
            f"{operation}() takes {len(params)} argument(s) ({', '.join(params) or 'none'}), "
            f"got {len(args)}"
        )
    bound = dict(zip(params, args, strict=False))
    for key, value in kwargs.items():
        name = _PARAM_ALIASES.get(key, key)
        if name not in params:
            raise MarshalError(f"{operation}() has no parameter {key!r} (parameters: {params})")
        if name in bound:
            raise MarshalError(f"{operation}() got argument {key!r} twice")
        bound[name] = value
    missing = [p for p in params if p not in bound]
    if missing:
        raise MarshalError(f"{operation}() misses argument(s) {', '.join(missing)}")
    return bound


def _integer(value: Any, what: str) -> int:
    if isinstance(value, bool | np.bool_):
        raise MarshalError(f"{what} must be an integer, got a boolean {value!r}")
    try:
        return operator.index(value)
    except TypeError:
        kind = type(value).__name__
        raise MarshalError(f"{what} must be an integer, got {kind} {value!r}") from None


def _boolean(value: Any, what: str) -> bool:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise MarshalError(f"{what} must be a boolean, got {type(value).__name__} {value!r}")


def _mode(value: Any) -> int:
    mode = _integer(value, "selectMode.mode (IDL short)")
    if not -(2**15) <= mode < 2**15:
        raise MarshalError(f"selectMode.mode {mode} does not fit an IDL short")
    return mode


def _right_left(value: Any, operation: str) -> RightLeftIdl:
    number = _integer(value, f"{operation}.type (IDL enum RightLeft)")
    if number not in (0, 1, 2):
        raise MarshalError(
            f"{operation}.type must be a RightLeft (RIGHT=0, LEFT=1, DUAL=2), got {value!r}"
        )
    return RightLeftIdl(number)


def _mask(value: Any) -> RedundantAxesMaskIdl:
    if not isinstance(value, RedundantAxesMask):
        raise MarshalError(
            "selectRedundancy.redundancy must be a RedundantAxesMask or {axis: bool}, got "
            f"{type(value).__name__}"
        )
    return RedundantAxesMaskIdl(
        **{
            IDL_FIELDS[f.name][0]: _boolean(getattr(value, f.name), f"RedundantAxesMask.{f.name}")
            for f in fields(value)
        }
    )


def _unmask(value: RedundantAxesMaskIdl) -> RedundantAxesMask:
    return RedundantAxesMask(
        **{name: bool(getattr(value, idl)) for name, (idl, _) in IDL_FIELDS.items()}
    )


def _hg_matrix(value: Any) -> list[list[float]]:
    try:
        rows = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise MarshalError(
            f"setControlPointOffset.offset must be a 3×4 HgMatrix of numbers, got {value!r}"
        ) from None
    if rows.shape != (3, 4):
        raise MarshalError(
            f"setControlPointOffset.offset must be a 3×4 HgMatrix (double[3][4]), got shape "
            f"{rows.shape}"
        )
    matrix: list[list[float]] = rows.tolist()
    return matrix


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        raise MarshalError(f"{what} must be a number, got {type(value).__name__} {value!r}")
    return float(value)


def _limits(value: Any) -> RedundantLimitIdl:
    if not isinstance(value, RedundantLimit):
        raise MarshalError(
            "setRedundantAxesLimit.limit must be a RedundantLimit or {axis: (lower, upper)}, "
            f"got {type(value).__name__}"
        )
    values: dict[str, LimitValueIdl] = {}
    for f in fields(value):
        limit = getattr(value, f.name)
        if not isinstance(limit, LimitValue):
            raise MarshalError(f"RedundantLimit.{f.name} must be a LimitValue, got {limit!r}")
        values[IDL_FIELDS[f.name][0]] = LimitValueIdl(
            _number(limit.upper, f"RedundantLimit.{f.name}.upper"),
            _number(limit.lower, f"RedundantLimit.{f.name}.lower"),
        )
    return RedundantLimitIdl(**values)


def _unlimit(value: RedundantLimitIdl) -> RedundantLimit:
    return RedundantLimit(
        **{
            name: LimitValue(float(getattr(value, idl).upper), float(getattr(value, idl).lower))
            for name, (idl, _) in IDL_FIELDS.items()
        }
    )


def _axis_name(name: Any, operation: str) -> str:
    if not isinstance(name, str) or not name or len(name) > MAX_AXIS_NAME:
        raise MarshalError(
            f"{operation}: an axis name must be a non-empty string of at most {MAX_AXIS_NAME} "
            f"characters, got {name!r}"
        )
    return name


def _few(form: Mapping[Any, Any], operation: str) -> None:
    if len(form) > MAX_NAMED_AXES:
        raise MarshalError(f"{operation}: at most {MAX_NAMED_AXES} axes, got {len(form)}")


def _named_mask(form: Mapping[Any, Any]) -> list[NamedAxisIdl]:
    """``{axis: bool}`` → the request's ``axes``."""
    _few(form, "selectRedundancy")
    return [
        NamedAxisIdl(
            _axis_name(name, "selectRedundancy"),
            _boolean(used, f"selectRedundancy[{name!r}]"),
        )
        for name, used in form.items()
    ]


def _named_limits(form: Mapping[Any, Any]) -> list[NamedAxisIdl]:
    """``{axis: (lower, upper)}`` (or a :class:`LimitValue`) → the request's ``axes``."""
    _few(form, "setRedundantAxesLimit")
    axes = []
    for name, value in form.items():
        what = f"setRedundantAxesLimit[{name!r}]"
        if isinstance(value, LimitValue):
            lower, upper = value.lower, value.upper
        elif isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2:
            lower, upper = value
        else:
            raise MarshalError(f"{what} must be (lower, upper) or a LimitValue, got {value!r}")
        limit = LimitValueIdl(_number(upper, f"{what}.upper"), _number(lower, f"{what}.lower"))
        axes.append(NamedAxisIdl(_axis_name(name, "setRedundantAxesLimit"), False, limit))
    return axes


def _received_axes(axes: Sequence[Any]) -> list[Any]:
    """The ``axes`` of a received named request (a foreign writer may send anything)."""
    if len(axes) > MAX_NAMED_AXES:
        raise ValueError(f"{len(axes)} named axes: at most {MAX_NAMED_AXES}")
    names = [str(a.name) for a in axes]
    for name in names:
        if not name or len(name) > MAX_AXIS_NAME:
            shown = name if len(name) <= 80 else f"{name[:80]}… ({len(name)} characters)"
            raise ValueError(f"bad axis name {shown!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"an axis named twice in {names}")
    return list(axes)


def _received_right_left(value: Any) -> RightLeft:
    """The ``type`` of a received request (a foreign writer may send any 32-bit number)."""
    number = int(getattr(value, "value", value))
    if number not in (0, 1, 2):
        raise ValueError(f"type {number} is no RightLeft (RIGHT=0, LEFT=1, DUAL=2)")
    return RightLeft(number)


class RedundancyConfigCodec:
    """Typed CDR calls of ``RedundancyConfig`` (see the module documentation).

    Python arguments, both ways: ``mode`` an ``int``; ``type`` a
    :class:`~redundancy.core.types.RightLeft`; ``isHoldOtherArm`` a ``bool``; ``redundancy`` a
    :class:`~redundancy.core.types.RedundantAxesMask`; ``offset`` a 3×4 nested list of floats
    (``HgMatrix``; any 3×4 array-like is accepted when sending); ``limit`` a
    :class:`~redundancy.core.types.RedundantLimit`. The result is a
    :class:`~redundancy.core.types.ReturnID`. Operations may be named the IDL way
    (``selectMode``) or the Python way (``select_mode``); the wire carries the IDL name.
    """

    request_type: type[Any] = RedundancyConfigRequest
    reply_type: type[Any] = RedundancyConfigReply

    def wire_operation(self, operation: str) -> str:
        try:
            return _IDL_OF[operation]
        except KeyError:
            raise UnknownOperationError(
                f"RedundancyConfig has no operation {operation!r}: expected one of "
                f"{', '.join(_OPERATIONS)}"
            ) from None

    def encode_request(
        self, guid: int, seq: int, operation: str, args: Sequence[Any], kwargs: Mapping[str, Any]
    ) -> RedundancyConfigRequest:
        name = self.wire_operation(operation)
        bound = _bind(name, args, kwargs)
        request = RedundancyConfigRequest(guid=guid, seq=seq, operation=name)
        if "mode" in bound:
            request.mode = _mode(bound["mode"])
        if "type" in bound:
            request.type = _right_left(bound["type"], name)
        if "isHoldOtherArm" in bound:
            request.isHoldOtherArm = _boolean(bound["isHoldOtherArm"], "selectMode.isHoldOtherArm")
        if "redundancy" in bound:
            if isinstance(bound["redundancy"], Mapping):
                request.named = True
                request.axes = _named_mask(bound["redundancy"])
            else:
                request.redundancy = _mask(bound["redundancy"])
        if "offset" in bound:
            request.offset = _hg_matrix(bound["offset"])
        if "limit" in bound:
            if isinstance(bound["limit"], Mapping):
                request.named = True
                request.axes = _named_limits(bound["limit"])
            else:
                request.limit = _limits(bound["limit"])
        return request

    def decode_request(self, message: Any) -> Call:
        name = str(message.operation)
        params = _OPERATIONS.get(name)
        if params is None:  # only the interface's operations: no other method of the provider
            shown = name if len(name) <= 80 else f"{name[:80]}… ({len(name)} characters)"
            raise UnknownOperationError(
                f"RedundancyConfig has no operation {shown!r}: expected one of "
                f"{', '.join(_OPERATIONS)}"
            )
        values: dict[str, Any] = {
            "mode": int(message.mode),
            "type": _received_right_left(message.type),
            "isHoldOtherArm": bool(message.isHoldOtherArm),
            "offset": [[float(x) for x in row] for row in message.offset],
        }
        if bool(message.named):
            axes = _received_axes(message.axes)
            values["redundancy"] = {a.name: bool(a.used) for a in axes}
            values["limit"] = {a.name: (float(a.limit.lower), float(a.limit.upper)) for a in axes}
        else:
            values["redundancy"] = _unmask(message.redundancy)
            values["limit"] = _unlimit(message.limit)
        return Call(name, tuple(values[p] for p in params), aliases=_PYTHON_OF.get(name, ()))

    def encode_reply(
        self, guid: int, seq: int, status: int, error: str, result: Any
    ) -> RedundancyConfigReply:
        reply = RedundancyConfigReply(guid=guid, seq=seq, status=int(status), error=error)
        if status == CallStatus.OK:
            rid = getattr(result, "id", None)
            comment = getattr(result, "comment", None)
            if isinstance(rid, bool) or not isinstance(rid, int) or not isinstance(comment, str):
                raise MarshalError(f"the operation returned {result!r}: expected a ReturnID")
            if not -(2**31) <= rid < 2**31:
                raise MarshalError(f"ReturnID.id {rid} does not fit an IDL long")
            reply.result = ReturnIDIdl(int(rid), comment)
        return reply

    def decode_reply(self, message: Any) -> tuple[int, str, Any]:
        result = ReturnID(int(message.result.id), str(message.result.comment))
        return int(message.status), str(message.error), result


register_service_codec(REDUNDANCY_CONFIG, RedundancyConfigCodec())
