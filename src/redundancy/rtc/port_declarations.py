"""Data ports declared on the component class, as a
:class:`~redundancy.rtc.parameters.Parameter` is for configuration::

    class Controller(Component):
        q_cur_in = in_port(TimedDoubleSeq)
        q_ref_out = out_port(TimedDoubleSeq)

The attribute's name is the port's name. :class:`~redundancy.rtc.component.Component`'s
constructor makes one port per declaration (bases first, then each class's in declaration
order) and stores it on the instance under the same name, so ``self.q_cur_in`` is the
instance's :class:`~redundancy.rtc.ports.InPort` — a plain attribute look-up: a declaration is
a non-data descriptor, which the instance's attribute shadows. Ports whose names are known
only at run time are declared with ``Component.add_in_port`` / ``add_out_port``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, TypeVar, overload

from redundancy.rtc.naming import declared_on
from redundancy.rtc.ports import NEWEST, ConnectorPolicy, InPort, OutPort

T = TypeVar("T")
P = TypeVar("P", bound="InPort[Any] | OutPort[Any]")


class PortDeclaration(Generic[P]):
    """A data port declared on a component class (see the module documentation); ``make``
    builds the port from its name and the owning component's name."""

    def __init__(self, make: Callable[[str, str], P], text: str) -> None:
        self.make = make
        self.name = ""
        self._text = text

    def __set_name__(self, owner: type[Any], name: str) -> None:
        self.name = name

    def __repr__(self) -> str:
        return f"{self._text} {self.name!r}"

    @overload
    def __get__(self, instance: None, owner: type[Any] | None = None) -> PortDeclaration[P]: ...

    @overload
    def __get__(self, instance: object, owner: type[Any] | None = None) -> P: ...

    def __get__(
        self, instance: object | None, owner: type[Any] | None = None
    ) -> P | PortDeclaration[P]:
        if instance is None:
            return self
        raise AttributeError(f"{self!r}: the component's constructor has not run")


def in_port(value_type: type[T], policy: ConnectorPolicy = NEWEST) -> PortDeclaration[InPort[T]]:
    """Declare a data in-port carrying ``value_type`` (``policy``: its default buffering)."""
    return PortDeclaration(
        lambda name, owner: InPort(name, value_type, owner, policy),
        f"in_port({value_type.__name__})",
    )


def out_port(value_type: type[T]) -> PortDeclaration[OutPort[T]]:
    """Declare a data out-port carrying ``value_type``."""
    return PortDeclaration(
        lambda name, owner: OutPort(name, value_type, owner), f"out_port({value_type.__name__})"
    )


def ports_of(cls: type[Any]) -> tuple[PortDeclaration[Any], ...]:
    """The data ports declared on ``cls`` and its bases, in declaration order."""
    return tuple(declared_on(cls, PortDeclaration).values())
