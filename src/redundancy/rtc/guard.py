"""In-port guards: what an in-port accepts from a transport it cannot trust.

Any participant of a DDS domain can write to the topic an in-port reads, so a component
declares, per in-port, what a value must look like (:class:`InputGuard`): a ``check`` that
returns why a value is refused (``None``: accepted) and, optionally, ``max_length``, the most
numbers a value may hold, which lets a transport refuse an oversized sample by its size before
decoding it (a 10⁶-element array must not cost the component its period).

A refused sample never reaches the port: the port keeps its last good value (and its age, so a
port fed only refused samples goes stale). :class:`Refusals` counts refused samples and logs
once per **episode** — a warning at the first refused sample of a run of refused samples (the
port, the reason), an info line at the first accepted sample after it (how many were refused).

Which transports apply guards: the DDS transport, for every sample it delivers
(:meth:`InPort.offer <redundancy.rtc.ports.InPort.offer>`). The in-process transport passes
values by reference between components of one process, which check their inputs in their cycle
as before (``docs/dds.md``, "Foreign writers").
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["InputGuard", "Refusals"]

logger = logging.getLogger("redundancy.rtc")


@dataclass(frozen=True)
class InputGuard:
    """What an in-port accepts.

    Attributes:
        check: ``check(value)`` is ``None`` for an acceptable value, else the reason it is
            refused (a short text naming the field). It must not raise.
        max_length: the most numbers a value may hold (``None``: no bound); a transport may
            refuse a larger sample undecoded.
    """

    check: Callable[[Any], str | None]
    max_length: int | None = None

    def __post_init__(self) -> None:
        length = self.max_length
        if length is not None and (isinstance(length, bool) or not isinstance(length, int)):
            raise ValueError(f"max_length must be an integer or None, got {length!r}")
        if length is not None and length < 0:
            raise ValueError(f"max_length must be ≥ 0, got {length}")


class Refusals:
    """The refused samples of one in-port (or requests of one provider, ``what="request"``):
    counts, and a log once per episode.

    Attributes:
        count: samples refused so far.
        episodes: runs of refused samples so far (a run ends at the next accepted sample).
        last_reason: why the latest refused sample was refused (``None`` before any).
        in_episode: whether the latest sample offered was refused.
    """

    def __init__(self, port: str, log: logging.Logger | None = None, what: str = "sample") -> None:
        self.port = port
        self.logger = log if log is not None else logger
        self.what = what
        self.count = 0
        self.episodes = 0
        self.last_reason: str | None = None
        self.in_episode = False
        self._count_at_start = 0

    def refuse(self, reason: str, received: float) -> None:
        """Count one refused sample (arrived at ``received`` [s]); a warning if it starts an
        episode."""
        self.count += 1
        self.last_reason = reason
        if not self.in_episode:
            self.in_episode = True
            self.episodes += 1
            self._count_at_start = self.count
            self.logger.warning(
                "t=%.3f s: %s refuses a %s: %s (further refusals are counted, not logged, "
                "until a good %s arrives)",
                received,
                self.port,
                self.what,
                reason,
                self.what,
            )

    def accept(self, received: float) -> None:
        """A sample was accepted (arrived at ``received`` [s]): ends an episode (an info line)."""
        if self.in_episode:
            self.in_episode = False
            self.logger.info(
                "t=%.3f s: %s accepts a %s again after %d refused",
                received,
                self.port,
                self.what,
                self.count - self._count_at_start + 1,
            )
