"""Data ports: typed out-ports that write time-stamped values, in-ports that hold them.

An :class:`OutPort` pushes every written value through its connectors; an :class:`InPort`
keeps what arrives according to its :class:`ConnectorPolicy`:

* ``newest`` (default, OpenRTM's "new" subscription): only the newest sample is kept;
  :meth:`InPort.read` returns it (again and again) and :meth:`InPort.is_new` says whether it
  arrived since the last read.
* ``fifo``: a bounded queue of ``length`` samples; :meth:`InPort.read` pops the oldest; when
  the queue is full the oldest sample is dropped (and counted in :attr:`InPort.dropped`).

Ports do not know the transport: connectors (see :mod:`redundancy.rtc.transport`) call
:meth:`InPort.receive`, or :meth:`InPort.offer` for a value from a writer that cannot be
trusted (another participant of a DDS domain): it passes the port's :class:`InputGuard` first
(:mod:`redundancy.rtc.guard`), and a refused value never reaches the port.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, Literal, Protocol, TypeVar

from redundancy.rtc.guard import InputGuard, Refusals
from redundancy.rtc.naming import OwnedPort
from redundancy.rtc.sample import Sample

T = TypeVar("T")

PolicyKind = Literal["newest", "fifo"]
POLICY_KINDS: tuple[PolicyKind, ...] = ("newest", "fifo")
DEFAULT_FIFO_LENGTH = 16


@dataclass(frozen=True, slots=True)
class ConnectorPolicy:
    """How an in-port buffers what arrives.

    Attributes:
        kind: ``"newest"`` (keep the newest sample only) or ``"fifo"`` (bounded queue).
        length: capacity of the fifo queue (samples, ≥ 1); 1 for ``newest``.
    """

    kind: PolicyKind = "newest"
    length: int = 1

    def __post_init__(self) -> None:
        if self.kind not in POLICY_KINDS:
            raise ValueError(f"unknown policy {self.kind!r}: expected one of {POLICY_KINDS}")
        if isinstance(self.length, bool) or not isinstance(self.length, int) or self.length < 1:
            raise ValueError(f"policy length must be an integer ≥ 1, got {self.length!r}")
        if self.kind == "newest" and self.length != 1:
            raise ValueError("policy 'newest' keeps one sample: its length must be 1")

    @classmethod
    def fifo(cls, length: int = DEFAULT_FIFO_LENGTH) -> ConnectorPolicy:
        """A fifo policy of ``length`` samples."""
        return cls("fifo", length)


NEWEST = ConnectorPolicy()


class Connector(Protocol[T]):
    """A link from one out-port to one or more in-ports, opened by a transport
    (:mod:`redundancy.rtc.transport`); the out-port's ``write`` calls :meth:`send`."""

    source: OutPort[T]
    targets: tuple[InPort[T], ...]
    policy: ConnectorPolicy | None

    def send(self, value: T, stamp: float) -> None:
        """Deliver one written value (stamp in seconds) towards every target."""
        ...

    def close(self) -> None:
        """Stop delivering and release transport resources."""
        ...


"""The default policy: keep the newest sample."""


class _Port(OwnedPort):
    """What all data ports share: a name, a value type and the owning component's name."""

    def __init__(self, name: str, value_type: type[Any], owner: str = "") -> None:
        super().__init__("port", name, owner)
        self.value_type = value_type

    def __repr__(self) -> str:
        type_name = getattr(self.value_type, "__name__", repr(self.value_type))
        return f"{type(self).__name__}({self.full_name!r}, {type_name})"


class OutPort(_Port, Generic[T]):
    """A data out-port carrying values of type ``T``.

    :attr:`last` keeps the last written sample (for loggers and tests); it costs nothing
    extra since the value is shared by reference (and the :class:`Sample` is made when it is
    first asked for, not at every write).
    """

    direction = "out"

    def __init__(self, name: str, value_type: type[T], owner: str = "") -> None:
        super().__init__(name, value_type, owner)
        self.connectors: list[Connector[T]] = []
        self._last: Sample[T] | None = None
        self._last_value: T | None = None
        self._last_stamp = 0.0
        self.write_count = 0

    @property
    def last(self) -> Sample[T] | None:
        """The last written sample (``received`` = ``stamp``), ``None`` before any write."""
        last = self._last
        if last is None and self.write_count:
            last = self._last = Sample(self._last_value, self._last_stamp, self._last_stamp)  # type: ignore[arg-type]
        return last

    @property
    def last_value(self) -> T | None:
        """The value of :attr:`last` (``None`` before any write), without making a sample."""
        return self._last_value

    @property
    def last_stamp(self) -> float:
        """The stamp of :attr:`last` [s] (0 before any write)."""
        return self._last_stamp

    def write(self, value: T, stamp: float) -> None:
        """Send ``value``, time-stamped ``stamp`` (seconds), to every connected in-port."""
        self._last = None
        self._last_value = value
        self._last_stamp = stamp
        self.write_count += 1
        for connector in self.connectors:
            connector.send(value, stamp)

    @property
    def connected(self) -> bool:
        """Whether at least one connector leaves this port."""
        return bool(self.connectors)


class InPort(_Port, Generic[T]):
    """A data in-port receiving values of type ``T``.

    An in-port has at most one incoming connector; the connector's policy (or the port's
    declared policy) decides the buffering, see the module's documentation.
    """

    direction = "in"

    def __init__(
        self, name: str, value_type: type[T], owner: str = "", policy: ConnectorPolicy = NEWEST
    ) -> None:
        super().__init__(name, value_type, owner)
        self.policy = policy
        self.connector: Connector[T] | None = None
        self._latest: Sample[T] | None = None
        self._new = False
        self._queue: deque[Sample[T]] = deque(maxlen=policy.length)
        self.received_count = 0
        self.dropped = 0
        """Samples lost because the fifo was full (always 0 under ``newest``)."""
        self.guard: InputGuard | None = None
        """What :meth:`offer` accepts (``None``: anything)."""
        self.refusals = Refusals(self.full_name)
        """Samples refused by the guard or by the transport (:attr:`refused`), logged once per
        episode."""

    def set_guard(
        self,
        check: Callable[[Any], str | None],
        max_length: int | None = None,
        logger: logging.Logger | None = None,
    ) -> None:
        """Guard the port against untrusted writers: :meth:`offer` refuses a value for which
        ``check(value)`` gives a reason; a transport may refuse a sample of more than
        ``max_length`` numbers undecoded. Refusals are logged on ``logger`` (the component's)."""
        self.guard = InputGuard(check, max_length)
        self.refusals = Refusals(self.full_name, logger)

    @property
    def refused(self) -> int:
        """Samples refused so far (by the guard, or by the transport before decoding)."""
        return self.refusals.count

    def offer(self, value: T, stamp: float, received: float) -> bool:
        """:meth:`receive` ``value`` if the guard accepts it, else :meth:`refuse` it; whether
        it was accepted (called by transports for values from untrusted writers)."""
        guard = self.guard
        if guard is not None:
            reason = guard.check(value)
            if reason is not None:
                self.refusals.refuse(reason, received)
                return False
            self.refusals.accept(received)
        self.receive(value, stamp, received)
        return True

    def refuse(self, reason: str, received: float) -> None:
        """Count a sample refused before it could be decoded (too large, undecodable): the port
        keeps its last good value."""
        self.refusals.refuse(reason, received)

    def set_policy(self, policy: ConnectorPolicy) -> None:
        """Change the buffering policy; samples queued so far are kept up to the new length."""
        self.policy = policy
        self._queue = deque(self._queue, maxlen=policy.length)

    def receive(self, value: T, stamp: float, received: float) -> None:
        """Take in one value (called by connectors; tests may call it to feed a component).

        Args:
            value: the data.
            stamp: the writer's time stamp, seconds.
            received: arrival time on the system clock, seconds.
        """
        self.receive_sample(Sample(value, stamp, received))

    def receive_sample(self, sample: Sample[T]) -> None:
        """:meth:`receive` a sample already made (a connector feeding several in-ports shares
        one; samples are immutable)."""
        self._latest = sample
        self.received_count += 1
        if self.policy is NEWEST or self.policy.kind == "newest":
            self._new = True
            return
        if len(self._queue) == self._queue.maxlen:
            self.dropped += 1
        self._queue.append(sample)

    def read(self) -> Sample[T] | None:
        """The next sample, or ``None`` if there is none.

        ``newest``: the newest sample received (again on every call; ``None`` before the
        first one); it is no longer :meth:`is_new` after this call.
        ``fifo``: the oldest queued sample, removed from the queue; ``None`` when empty.
        """
        if self.policy.kind == "newest":
            self._new = False
            return self._latest
        return self._queue.popleft() if self._queue else None

    def read_all(self) -> list[Sample[T]]:
        """Every sample not yet read, oldest first (``newest``: the newest one if it is new)."""
        if self.policy.kind == "newest":
            if not self._new or self._latest is None:
                return []
            self._new = False
            return [self._latest]
        samples = list(self._queue)
        self._queue.clear()
        return samples

    def is_new(self) -> bool:
        """Whether a sample arrived that :meth:`read` has not returned yet."""
        if self.policy.kind == "newest":
            return self._new
        return bool(self._queue)

    @property
    def pending(self) -> int:
        """Number of samples not yet read (0 or 1 under ``newest``)."""
        if self.policy.kind == "newest":
            return int(self._new)
        return len(self._queue)

    @property
    def latest(self) -> Sample[T] | None:
        """The newest sample received, without consuming anything (``None`` before any)."""
        return self._latest

    def age(self, now: float) -> float:
        """Seconds since the newest sample arrived, at time ``now`` (seconds).

        ``math.inf`` before anything was received, so ``port.age(now) > timeout`` also
        catches a port that never got data. (The age of the data itself, by the writer's
        stamp, is ``now - port.latest.stamp``.)
        """
        if self._latest is None:
            return math.inf
        return now - self._latest.received

    @property
    def connected(self) -> bool:
        """Whether a connector feeds this port."""
        return self.connector is not None
