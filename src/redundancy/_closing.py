"""A resource closed by ``close()`` is a context manager: ``with`` closes it.

The house's one spelling of ``__enter__``/``__exit__`` for the writers, renderers and servers
(``contextlib.closing`` wraps an object; this is a base class, so the object itself is the
context manager and type checkers see its own type from ``with``)."""

from __future__ import annotations

import abc
from types import TracebackType
from typing import Self

__all__ = ["Closing"]


class Closing(abc.ABC):
    """Base class: ``with obj:`` returns ``obj`` and calls :meth:`close` on the way out, also
    when the block raises."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release the resource (a second call does nothing or is harmless)."""

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
