"""A seeded model of a loaded machine's cycles, for tests and benchmarks.

On a busy computer a component's cycles do not come exactly once a period: one starts late
and the context catches up with a burst, one is lost, one runs twice, one overruns by
several periods and the cycles it spans are lost. :class:`JitterModel` injects these on
purpose, deterministically for a given seed, into any execution context
(:meth:`~redundancy.rtc.execution.ExecutionContext.set_jitter`), so that the behaviour of a
system under load is tested by design instead of by accident.

Per component, every cycle that falls due (step ``k``, time ``start + k·period``) meets one
event, drawn from its own random stream (the seed and the component's name):

* **late** (probability ``late``): the cycle waits ``m`` periods (``late_periods``, uniform);
  at step ``k + m`` it runs, followed at once by the ``m`` cycles that fell due while it
  waited (a catch-up burst of ``m + 1`` cycles);
* **skipped** (``skip``): the cycle is lost;
* **doubled** (``double``): the cycle runs twice in a row;
* **overrun** (``overrun``): the cycle runs and takes ``m`` more periods (``overrun_periods``);
  the ``m`` cycles that fall due meanwhile are lost (a real-time context restarts its schedule
  after a step more than a period late);
* otherwise it runs once, on time.

A cycle always runs with ``now`` (and the system clock) at its own due time, as a real-time
context passes the scheduled time to a late step. ``only`` names the components that jitter
(default: all).
"""

from __future__ import annotations

import re
import zlib
from dataclasses import dataclass, field

import numpy as np

__all__ = ["CycleSchedule", "JitterModel"]

_RANGE = re.compile(r"^\s*(\d+)\s*-\s*(\d+)\s*$")


@dataclass(frozen=True)
class JitterModel:
    """Rates (probabilities per cycle, each in [0, 1], together ≤ 1) and ranges (periods) of
    the events of the module documentation; ``seed`` makes it reproducible."""

    seed: int = 0
    late: float = 0.0
    late_periods: tuple[int, int] = (1, 3)
    skip: float = 0.0
    double: float = 0.0
    overrun: float = 0.0
    overrun_periods: tuple[int, int] = (1, 5)
    only: frozenset[str] | None = field(default=None)

    def __post_init__(self) -> None:
        rates = {"late": self.late, "skip": self.skip, "double": self.double}
        rates["overrun"] = self.overrun
        for name, rate in rates.items():
            if not (isinstance(rate, int | float) and 0.0 <= rate <= 1.0):
                raise ValueError(f"jitter rate {name} must be in [0, 1], got {rate!r}")
        if sum(rates.values()) > 1.0 + 1e-12:
            raise ValueError(f"jitter rates add up to more than 1: {rates}")
        for name, (lo, hi) in (
            ("late_periods", self.late_periods),
            ("overrun_periods", self.overrun_periods),
        ):
            if not (isinstance(lo, int) and isinstance(hi, int) and 1 <= lo <= hi):
                raise ValueError(f"{name} must be 1 ≤ low ≤ high periods, got {(lo, hi)!r}")

    @classmethod
    def parse(cls, text: str) -> JitterModel:
        """The model of a command-line text: comma-separated ``key=value``, e.g.
        ``"late=0.1:1-3,skip=0.02,double=0.02,overrun=0.01:1-5,seed=7,only=A+B"`` (a rate,
        optionally ``:low-high`` periods; ``only`` joins component names with ``+``).

        Raises:
            ValueError: an unknown key, a bad number or range, rates out of [0, 1].
        """
        values: dict[str, object] = {}
        for item in (part.strip() for part in text.split(",")):
            if not item:
                continue
            key, sep, value = item.partition("=")
            key, value = key.strip(), value.strip()
            if not sep or not value:
                raise ValueError(f"jitter: expected key=value, got {item!r}")
            if key == "seed":
                values["seed"] = _number(int, value, item)
            elif key == "only":
                values["only"] = frozenset(n.strip() for n in value.split("+") if n.strip())
            elif key in ("late", "overrun"):
                rate, colon, span = value.partition(":")
                values[key] = _number(float, rate, item)
                if colon:
                    match = _RANGE.match(span)
                    if match is None:
                        raise ValueError(f"jitter: expected low-high periods in {item!r}")
                    values[f"{key}_periods"] = (int(match[1]), int(match[2]))
            elif key in ("skip", "double"):
                values[key] = _number(float, value, item)
            else:
                raise ValueError(
                    f"jitter: unknown key {key!r} (late, skip, double, overrun, seed, only)"
                )
        return cls(**values)  # type: ignore[arg-type]

    def to_text(self) -> str:
        """The command-line text of this model (:meth:`parse` reads it back)."""
        lo, hi = self.late_periods
        olo, ohi = self.overrun_periods
        text = (
            f"late={self.late!r}:{lo}-{hi},skip={self.skip!r},double={self.double!r},"
            f"overrun={self.overrun!r}:{olo}-{ohi},seed={self.seed}"
        )
        return text + (f",only={'+'.join(sorted(self.only))}" if self.only is not None else "")

    def applies_to(self, name: str) -> bool:
        """Whether component ``name`` jitters."""
        return self.only is None or name in self.only

    def schedule(self, name: str) -> CycleSchedule:
        """The cycle schedule of component ``name`` (its own stream of the seed)."""
        rng = np.random.default_rng([self.seed & 0xFFFFFFFF, zlib.crc32(name.encode())])
        return CycleSchedule(self, rng)

    def describe(self) -> str:
        """One line for logs and summaries."""
        lo, hi = self.late_periods
        olo, ohi = self.overrun_periods
        who = "all components" if self.only is None else "+".join(sorted(self.only))
        return (
            f"seed {self.seed}: late {self.late:g} ({lo}-{hi} periods), skip {self.skip:g}, "
            f"double {self.double:g}, overrun {self.overrun:g} ({olo}-{ohi} periods); {who}"
        )


def _number(kind: type[int] | type[float], text: str, item: str) -> int | float:
    try:
        return kind(text)
    except ValueError:
        raise ValueError(f"jitter: not a number in {item!r}") from None


class CycleSchedule:
    """Which cycles of one component run at each step (see the module documentation).

    Attributes:
        counts: how many cycles met each event so far (``on_time``, ``late``, ``skip``,
            ``double``, ``overrun``; ``lost``: cycles lost to an overrun, ``caught_up``: cycles
            that fell due while a late one waited and ran in its burst).
    """

    def __init__(self, model: JitterModel, rng: np.random.Generator) -> None:
        self.model = model
        self._rng = rng
        self._pending: list[int] = []
        self._wait_until = -1
        self._busy_until = -1
        m = model
        self._edges = np.cumsum([m.late, m.skip, m.double, m.overrun])
        self.counts = dict.fromkeys(
            ("on_time", "late", "skip", "double", "overrun", "lost", "caught_up"), 0
        )

    def runs(self, k: int) -> list[int]:
        """The due steps of the cycles to run at step ``k`` (called once per step, in order):
        ``[]``, ``[k]``, ``[k, k]`` or a catch-up burst ``[k - m, …, k]``."""
        if k < self._busy_until:
            self.counts["lost"] += 1
            return []
        self._pending.append(k)
        if k < self._wait_until:
            self.counts["caught_up"] += 1
            return []
        if self._wait_until >= 0:  # the late cycle and the ones it held up
            self._wait_until = -1
            self.counts["caught_up"] += 1
            burst, self._pending = self._pending, []
            return burst
        u = float(self._rng.random())
        event = int(np.searchsorted(self._edges, u, side="right"))
        self._pending = []
        if event == 0:  # late
            lo, hi = self.model.late_periods
            self._wait_until = k + int(self._rng.integers(lo, hi + 1))
            self._pending = [k]
            self.counts["late"] += 1
            return []
        if event == 1:
            self.counts["skip"] += 1
            return []
        if event == 2:
            self.counts["double"] += 1
            return [k, k]
        if event == 3:
            lo, hi = self.model.overrun_periods
            self._busy_until = k + 1 + int(self._rng.integers(lo, hi + 1))
            self.counts["overrun"] += 1
        else:
            self.counts["on_time"] += 1
        return [k]
