"""Configuration parameters: typed, with defaults, settable from the system file.

Declare them as class attributes of a component::

    class Trajectory(Component):
        max_speed = Parameter(float, 0.5, "hand speed limit, m/s")

Read them as plain attributes (``self.max_speed`` is a ``float``); set them with
:meth:`Component.configure <redundancy.rtc.component.Component.configure>` (what the system
file's ``config:`` does) or by assignment. Either way the value is checked against the
declared type: ``bool`` accepts only booleans, ``int`` integers (not booleans), ``float``
integers or floats (stored as ``float``), ``tuple`` a list or tuple (stored as a tuple);
any other type must match by ``isinstance``. A ``convert`` function replaces that check
(it receives the raw value and returns the parameter's value or raises ``ValueError``).
Defaults should be immutable (numbers, strings, tuples).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, TypeVar, overload

from redundancy.rtc.errors import ParameterError
from redundancy.rtc.naming import declared_on

T = TypeVar("T")

_VALUES_ATTRIBUTE = "_parameter_values"


class Parameter(Generic[T]):
    """A typed configuration parameter of a component (a data descriptor).

    Args:
        kind: the value type (``float``, ``int``, ``bool``, ``str``, ``tuple``, …).
        default: the value until configured; state its unit in ``doc``.
        doc: one line: meaning and unit (seconds, metres, degrees …).
        convert: optional conversion/check of a raw value, raising ``ValueError``.
    """

    def __init__(
        self,
        kind: type[T],
        default: T,
        doc: str = "",
        *,
        convert: Callable[[Any], T] | None = None,
    ) -> None:
        self.kind = kind
        self.doc = doc
        self.convert = convert
        self.name = ""
        self.owner_name = ""
        self.default = self.check(default)

    def __set_name__(self, owner: type[Any], name: str) -> None:
        self.name = name
        self.owner_name = owner.__name__

    @overload
    def __get__(self, instance: None, owner: type[Any] | None = None) -> Parameter[T]: ...

    @overload
    def __get__(self, instance: object, owner: type[Any] | None = None) -> T: ...

    def __get__(self, instance: object | None, owner: type[Any] | None = None) -> T | Parameter[T]:
        if instance is None:
            return self
        values: dict[str, Any] | None = instance.__dict__.get(_VALUES_ATTRIBUTE)
        if values is None:
            return self.default
        return values.get(self.name, self.default)  # type: ignore[no-any-return]

    def __set__(self, instance: object, value: T) -> None:
        values: dict[str, Any] = instance.__dict__.setdefault(_VALUES_ATTRIBUTE, {})
        values[self.name] = self.check(value)

    def check(self, value: object) -> T:
        """Return ``value`` as this parameter's type, or raise :class:`ParameterError`."""
        if self.convert is not None:
            try:
                return self.convert(value)
            except (ValueError, TypeError) as error:
                raise ParameterError(f"parameter {self.label}: {error}") from None
        kind: type[Any] = self.kind
        ok: bool
        if kind is bool:
            ok = isinstance(value, bool)
        elif kind is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif kind is float:
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if ok:
                value = float(value)  # type: ignore[arg-type]
        elif kind is tuple:
            ok = isinstance(value, list | tuple)
            if ok:
                value = tuple(value)  # type: ignore[arg-type]
        else:
            ok = isinstance(value, kind)
        if not ok:
            raise ParameterError(
                f"parameter {self.label} expects {kind.__name__}, "
                f"got {type(value).__name__} {value!r}"
            )
        return value  # type: ignore[return-value]

    @property
    def label(self) -> str:
        """``'Owner.name'`` for messages."""
        return f"{self.owner_name}.{self.name}" if self.owner_name else repr(self.name)

    def __repr__(self) -> str:
        return f"Parameter({self.kind.__name__}, {self.default!r}, {self.doc!r})"


def parameters_of(cls: type[Any]) -> dict[str, Parameter[Any]]:
    """The parameters declared on ``cls`` and its bases, by name, in declaration order."""
    return declared_on(cls, Parameter)
