"""Staleness of in-ports: an input whose newest value is too old is treated as missing.

Over DDS a component learns that its writer is gone only because nothing new arrives.
:class:`StaleWatch` turns :meth:`InPort.age <redundancy.rtc.InPort.age>` (seconds since the
newest value *arrived*, on the reader's clock; no clock agreement between processes needed)
into a decision and a log that a supervisor can read:

* an in-port is **stale** at ``now`` once it has had a value and its newest one is older than
  ``max_age_s`` (a port that never had a value is not stale: the component's start-up logic
  covers it);
* an **episode** runs from the first stale cycle to the first cycle on which every watched port
  is fresh again; its start is logged as a warning (the ports and their ages, what the component
  does meanwhile), its end as an info line (how long it lasted), each once.

In-process every input is renewed every cycle (its age is 0 or one period), so with the default
bound of a few periods nothing is ever stale there.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from redundancy.rtc import InPort, Parameter

__all__ = ["DEFAULT_MAX_AGE_S", "StaleWatch", "max_age_parameter"]

DEFAULT_MAX_AGE_S = 0.05
"""The default bound: five periods of the sample system (10 ms), well above a loopback hop."""


def _positive_seconds(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0.0:
        raise ValueError(f"expected a positive number of seconds, got {value!r}")
    return float(value)


def max_age_parameter(stale: str) -> Parameter[float]:
    """The ``max_age_s`` parameter of a component: ``stale`` says which inputs it bounds and
    what the component does then."""
    return Parameter(
        float,
        DEFAULT_MAX_AGE_S,
        f"{stale} [s] (.inf: never)",
        convert=_positive_seconds,
    )


class StaleWatch:
    """Watches the age of some in-ports of one component (see the module documentation).

    Args:
        ports: the in-ports watched together (one episode for all of them).
        logger: the component's logger.
        action: what the component does while they are stale, for the log
            ("keeping the last command").

    Attributes:
        cycles: cycles on which :meth:`stale` found a stale port.
        episodes: episodes started.
        since: the time the current episode started [s] (``None`` outside an episode).
    """

    def __init__(self, ports: Sequence[InPort[Any]], logger: logging.Logger, action: str) -> None:
        self.ports = tuple(ports)
        self.logger = logger
        self.action = action
        self.cycles = 0
        self.episodes = 0
        self.since: float | None = None
        self._cycles_at_start = 0

    def reset(self) -> None:
        """Forget the current episode (on activation); the counters are kept."""
        self.since = None

    def stale(self, now: float, max_age_s: float) -> tuple[InPort[Any], ...]:
        """The watched ports that are stale at ``now`` (empty: none). Logs an episode's start
        and end; counts the stale cycles."""
        stale: tuple[InPort[Any], ...] = ()
        for port in self.ports:  # InPort.age of a port that had a value, without the calls
            latest = port.latest
            if latest is not None and now - latest.received > max_age_s:
                stale += (port,)
        if stale:
            self.cycles += 1
            if self.since is None:
                self.since = now
                self.episodes += 1
                self._cycles_at_start = self.cycles
                ages = ", ".join(f"{p.name} ({p.age(now):.3f} s old)" for p in stale)
                self.logger.warning(
                    "t=%.3f s: stale input: %s > max_age_s = %g s: %s",
                    now,
                    ages,
                    max_age_s,
                    self.action,
                )
        elif self.since is not None:
            self.logger.info(
                "t=%.3f s: inputs fresh again after %.3f s (%d stale cycles)",
                now,
                now - self.since,
                self.cycles - self._cycles_at_start + 1,
            )
            self.since = None
        return stale
