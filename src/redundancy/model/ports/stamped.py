"""What the port functions of this package take as a port value besides plain sequences: any
object with a time stamp ``tm`` [s] and a sequence ``data`` of numbers — the framework's
:class:`~redundancy.rtc.TimedDoubleSeq` is one. The model layer does not import the framework."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, TypeGuard, runtime_checkable

__all__ = ["Stamped", "is_stamped"]


@runtime_checkable
class Stamped(Protocol):
    """A port value: time stamp ``tm`` [s] and ``data`` in the port's units."""

    @property
    def tm(self) -> float: ...

    @property
    def data(self) -> Sequence[float]: ...


def is_stamped(value: object) -> TypeGuard[Stamped]:
    """``isinstance(value, Stamped)``, at the cost of two ``hasattr``: a runtime-checkable
    protocol's ``isinstance`` walks the protocol's attributes on every call (its cost:
    docs/benchmarks.md, issue 13), and the port functions ask it for every value of every
    cycle. Same answer: a protocol of two properties is matched by the presence of both
    attributes."""
    return hasattr(value, "tm") and hasattr(value, "data")
