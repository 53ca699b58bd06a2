"""Service calls over DDS: request and reply types, and how a call maps to them.

A provided service port ``C.svc`` answers on two topics (ROS 2 style, see
:mod:`~redundancy.rtc.dds.naming`): requests on ``rq/<ns>/C/svcRequest``, replies on
``rr/<ns>/C/svcReply``. Every request and reply starts with the two fields of
``rmw_cyclonedds``' request header — ``guid`` (uint64, the calling client) and ``seq`` (int64,
the call's number) — which match a reply to its call; then come the operation and its
arguments.

An interface with typed CDR structs registers its codec (:func:`register_service_codec`; the
sample system's ``RedundancyConfig`` codec is :mod:`redundancy.components.config_codec`,
registered when :mod:`redundancy.components` is imported). Any other interface uses a generic
JSON codec: ``redundancy::srv::dds_::JsonCall_Request_`` (``guid``, ``seq``, ``operation``,
``arguments``: a JSON object ``{"args": [...], "kwargs": {...}}``) and ``..._Response_``
(``guid``, ``seq``, ``status``, ``error``, ``result``: JSON).

As with CORBA, arguments that do not fit the request type are refused on the caller's side
(:class:`~redundancy.rtc.dds.errors.MarshalError`) before anything is sent.

No ``from __future__ import annotations`` here: Cyclone DDS reads the field annotations.
"""

import enum
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Protocol

import numpy as np
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import int32, int64, uint64

from redundancy.rtc.dds.errors import MarshalError
from redundancy.rtc.errors import UnknownOperationError

__all__ = [
    "Call",
    "CallStatus",
    "JsonCodec",
    "ServiceCodec",
    "register_service_codec",
    "service_codec",
]


class CallStatus(enum.IntEnum):
    """``status`` of a reply."""

    OK = 0
    UNKNOWN_OPERATION = 1
    """The provider has no such operation."""
    BAD_REQUEST = 2
    """The provider could not decode the request."""
    PROVIDER_ERROR = 3
    """The operation raised; ``error`` is ``"Type: message"``."""
    BAD_RESULT = 4
    """The operation's result does not fit the reply type."""


@dataclass
class JsonRequest(IdlStruct, typename="redundancy::srv::dds_::JsonCall_Request_"):
    """A call of any interface: header, operation, JSON arguments."""

    guid: uint64 = 0
    seq: int64 = 0
    operation: str = ""
    arguments: str = "{}"


@dataclass
class JsonReply(IdlStruct, typename="redundancy::srv::dds_::JsonCall_Response_"):
    """A reply of any interface: header, status, error text, JSON result."""

    guid: uint64 = 0
    seq: int64 = 0
    status: int32 = 0
    error: str = ""
    result: str = "null"


# ------------------------------------------------------------------------------ codecs
@dataclass(frozen=True)
class Call:
    """A decoded request: the operation (wire name) and its Python arguments."""

    operation: str
    args: tuple[Any, ...] = ()
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    aliases: tuple[str, ...] = ()
    """Other names of the operation on the provider (``select_mode`` for ``selectMode``)."""

    def method_names(self) -> tuple[str, ...]:
        """Names to look the operation up on the provider's implementation, in order."""
        return (self.operation, *self.aliases)


class ServiceCodec(Protocol):
    """How calls of one interface become request/reply messages and back."""

    request_type: type[Any]
    reply_type: type[Any]

    def wire_operation(self, operation: str) -> str:
        """The operation's name on the wire (raise ``UnknownOperationError`` if none)."""
        ...

    def encode_request(
        self, guid: int, seq: int, operation: str, args: Sequence[Any], kwargs: Mapping[str, Any]
    ) -> Any:
        """The request message (raise ``MarshalError`` for arguments that do not fit)."""
        ...

    def decode_request(self, message: Any) -> Call:
        """The call a request carries."""
        ...

    def encode_reply(self, guid: int, seq: int, status: int, error: str, result: Any) -> Any:
        """The reply message (raise ``MarshalError`` for a result that does not fit)."""
        ...

    def decode_reply(self, message: Any) -> tuple[int, str, Any]:
        """``(status, error, result)`` of a reply."""
        ...


def _to_json(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, enum.Enum):
        return value.value
    if hasattr(value, "__dataclass_fields__"):
        return {f.name: getattr(value, f.name) for f in fields(value)}
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def _dumps(value: Any, what: str) -> str:
    try:
        return json.dumps(value, default=_to_json, allow_nan=True)
    except (TypeError, ValueError) as error:
        raise MarshalError(f"{what} cannot be sent as JSON: {error}") from None


class JsonCodec:
    """Calls of any interface with JSON arguments and result (see the module documentation).

    Numbers, strings, booleans, ``None``, lists, dicts, numpy arrays (as lists), enums (their
    value) and dataclasses (dicts of their fields) can be sent; they arrive as JSON values
    (tuples as lists, dataclasses as dicts). ``NaN`` and infinities cross as JSON's
    ``NaN``/``Infinity``.
    """

    request_type: type[Any] = JsonRequest
    reply_type: type[Any] = JsonReply

    def wire_operation(self, operation: str) -> str:
        if not operation or operation.startswith("_"):
            raise UnknownOperationError(f"invalid operation name {operation!r}")
        return operation

    def encode_request(
        self, guid: int, seq: int, operation: str, args: Sequence[Any], kwargs: Mapping[str, Any]
    ) -> JsonRequest:
        payload = _dumps({"args": list(args), "kwargs": dict(kwargs)}, f"{operation}() arguments")
        return JsonRequest(guid, seq, self.wire_operation(operation), payload)

    def decode_request(self, message: Any) -> Call:
        payload = json.loads(message.arguments)
        args = payload.get("args", [])
        kwargs = payload.get("kwargs", {})
        if not isinstance(args, list) or not isinstance(kwargs, dict):
            raise ValueError("arguments must be {'args': [...], 'kwargs': {...}}")
        return Call(str(message.operation), tuple(args), kwargs)

    def encode_reply(self, guid: int, seq: int, status: int, error: str, result: Any) -> JsonReply:
        text = _dumps(result, "the result") if status == CallStatus.OK else "null"
        return JsonReply(guid, seq, int(status), error, text)

    def decode_reply(self, message: Any) -> tuple[int, str, Any]:
        return int(message.status), str(message.error), json.loads(message.result)


_CODECS: dict[str, ServiceCodec] = {}
_JSON = JsonCodec()


def register_service_codec(interface: str, codec: ServiceCodec) -> None:
    """Use ``codec`` for the service ports of ``interface`` (both sides must agree)."""
    _CODECS[interface] = codec


def service_codec(interface: str) -> ServiceCodec:
    """The codec of ``interface``: registered, else :class:`JsonCodec`."""
    return _CODECS.get(interface, _JSON)
