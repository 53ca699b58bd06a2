"""What the port functions of this package take as a port value besides plain sequences: any
object with a time stamp ``tm`` [s] and a sequence ``data`` of numbers — the framework's
:class:`~redundancy.rtc.TimedDoubleSeq` is one. The model layer does not import the framework."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

__all__ = ["Stamped"]


@runtime_checkable
class Stamped(Protocol):
    """A port value: time stamp ``tm`` [s] and ``data`` in the port's units."""

    @property
    def tm(self) -> float: ...

    @property
    def data(self) -> Sequence[float]: ...
