"""Execution contexts: what steps the components, in a fixed order, at a fixed period.

Both contexts keep simulated time on a :class:`~redundancy.rtc.clock.Clock`: step ``k``
runs at ``now = start + k · period_s`` (computed, not accumulated, so it does not drift),
every component's :meth:`~redundancy.rtc.component.Component.execute` is called in order
with that ``now``, then the clock shows the time of the next step.

* :class:`SteppedExecutionContext` runs the steps back to back, as fast as the machine
  allows: deterministic, for simulation and tests.
* :class:`RealTimeExecutionContext` sleeps so that step ``k`` starts ``k · period_s`` of
  wall time after :meth:`~RealTimeExecutionContext.run` began, and counts overruns (steps
  that end after the next one should have started).

A component in ERROR gets ``on_error(now)`` instead of ``on_execute(now)``; the others go on.

Both contexts take a seeded :class:`~redundancy.rtc.jitter.JitterModel`
(:meth:`ExecutionContext.set_jitter`): late, skipped, doubled and overrunning cycles of chosen
components, for tests and benchmarks of a system under load.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence

from redundancy.rtc.clock import Clock
from redundancy.rtc.component import Component, ComponentState
from redundancy.rtc.jitter import CycleSchedule, JitterModel

logger = logging.getLogger("redundancy.rtc.execution")

StepListener = Callable[[float], None]
"""Called after every step with that step's time, seconds."""


class ExecutionContext:
    """Common part of both contexts.

    Args:
        components: the components, in execution order.
        period_s: the period, seconds (> 0).
        clock: the system clock to advance (a new one at 0 s if omitted).
    """

    def __init__(
        self, components: Sequence[Component], period_s: float, clock: Clock | None = None
    ) -> None:
        if not (isinstance(period_s, int | float) and math.isfinite(period_s) and period_s > 0):
            raise ValueError(f"period_s must be a positive number of seconds, got {period_s!r}")
        names = [c.name for c in components]
        if len(set(names)) != len(names):
            raise ValueError(f"a component appears twice in the execution order: {names}")
        self.components: tuple[Component, ...] = tuple(components)
        self.period_s = float(period_s)
        self.clock = clock if clock is not None else Clock()
        self.start_time = self.clock.now
        """Simulated time of step 0, seconds."""
        self.steps = 0
        """Steps executed so far."""
        self._listeners: list[StepListener] = []
        self._stop_requested = False
        self.jitter: JitterModel | None = None
        """The injected jitter (:meth:`set_jitter`), None: every cycle on time."""
        self._schedules: list[CycleSchedule | None] = [None] * len(self.components)

    def set_jitter(self, model: JitterModel | None) -> None:
        """Inject ``model``'s late, skipped, doubled and overrunning cycles from the next step
        on (each component that it applies to gets its own seeded schedule); None: none."""
        self.jitter = model
        self._schedules = [
            model.schedule(c.name) if model is not None and model.applies_to(c.name) else None
            for c in self.components
        ]

    def jitter_counts(self) -> dict[str, dict[str, int]]:
        """The injected events so far, by component (empty without jitter)."""
        return {
            c.name: dict(s.counts)
            for c, s in zip(self.components, self._schedules, strict=True)
            if s is not None
        }

    @property
    def now(self) -> float:
        """Simulated time, seconds: that of the running step, or of the next one between steps."""
        return self.clock.now

    def time_of_step(self, k: int) -> float:
        """Simulated time of step ``k``, seconds."""
        return self.start_time + k * self.period_s

    def steps_in(self, duration_s: float) -> int:
        """How many steps cover ``duration_s`` seconds (rounded down, with a 1e-9 tolerance)."""
        if duration_s < 0:
            raise ValueError(f"duration_s must be ≥ 0, got {duration_s!r}")
        return math.floor(duration_s / self.period_s + 1e-9)

    def add_step_listener(self, listener: StepListener) -> None:
        """Call ``listener(now)`` after every step (loggers, progress bars)."""
        self._listeners.append(listener)

    def activate(self) -> None:
        """Initialize the CREATED components, then activate every INACTIVE one, in order."""
        for component in self.components:
            if component.state is ComponentState.CREATED:
                component.initialize()
            if component.state is ComponentState.INACTIVE:
                component.activate()

    def deactivate(self) -> None:
        """Deactivate every ACTIVE component, in order."""
        for component in self.components:
            if component.state is ComponentState.ACTIVE:
                component.deactivate()

    def stop(self) -> None:
        """Ask a running :meth:`run` to return after the current step (thread-safe)."""
        self._stop_requested = True

    def step(self) -> None:
        """Execute one step: every component once, in order, at the step's time."""
        now = self.time_of_step(self.steps)
        self.clock.now = now
        if self.jitter is None:  # every cycle on time: no schedules to consult
            for component in self.components:
                component.execute(now)
            self._finish_step(now)
            return
        for component, schedule in zip(self.components, self._schedules, strict=True):
            if schedule is None:
                component.execute(now)
                continue
            for due in schedule.runs(self.steps):  # a jittered cycle runs at its due time
                self.clock.now = self.time_of_step(due)
                component.execute(self.clock.now)
            self.clock.now = now
        self._finish_step(now)

    def _finish_step(self, now: float) -> None:
        """Count the step, call the step listeners, show the next step's time."""
        self.steps += 1
        for listener in self._listeners:
            listener(now)
        self.clock.now = self.time_of_step(self.steps)


class SteppedExecutionContext(ExecutionContext):
    """Steps back to back in simulated time, as fast as the machine allows."""

    def run(self, duration_s: float) -> int:
        """Run the steps that cover ``duration_s`` simulated seconds; return how many ran.

        Returns early, after the current step, if :meth:`stop` is called.
        """
        self._stop_requested = False
        count = 0
        for _ in range(self.steps_in(duration_s)):
            if self._stop_requested:
                break
            self.step()
            count += 1
        return count


class RealTimeExecutionContext(ExecutionContext):
    """Steps at the period in wall time, sleeping between steps.

    Args:
        wall_clock: monotonic wall time, seconds (``time.perf_counter``).
        sleep: sleeps a number of seconds (``time.sleep``).

        keep_time_base: what follows a step more than a period late. False (default): the
            schedule restarts from that moment (simulated time then runs behind the wall
            clock by the stall). True: the cycles whose start has passed are dropped
            (:attr:`dropped_cycles`) and the next one starts on the original schedule, so that
            step ``k`` always runs at ``k · period_s`` after the start: processes sharing a time
            base (``redundancy component --epoch``) keep it, and their order, through a stall.

    Attributes:
        overruns: steps that ended after the start time of the next step.
        worst_overrun_s: the largest such lateness, seconds.
        dropped_cycles: cycles dropped after a stall (``keep_time_base``).

    A late step is followed at once by the next one (catching up) unless it is more than a
    period late: then the schedule restarts, or the passed cycles are dropped.
    """

    def __init__(
        self,
        components: Sequence[Component],
        period_s: float,
        clock: Clock | None = None,
        *,
        wall_clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
        keep_time_base: bool = False,
    ) -> None:
        super().__init__(components, period_s, clock)
        self._wall_clock = wall_clock
        self._sleep = sleep
        self.keep_time_base = keep_time_base
        self.overruns = 0
        self.worst_overrun_s = 0.0
        self.dropped_cycles = 0

    def run(self, duration_s: float) -> int:
        """Run the steps that cover ``duration_s`` seconds in real time; return how many ran
        (cycles dropped after a stall cover time too: :attr:`steps` counts them)."""
        self._stop_requested = False
        overruns_before = self.overruns
        count = self.steps_in(duration_s)
        anchor = self._wall_clock()
        done = 0
        k = 0
        while k < count:
            if self._stop_requested:
                break
            self.step()
            done += 1
            k += 1
            deadline = anchor + k * self.period_s
            wall = self._wall_clock()
            lateness = wall - deadline
            if lateness > 0:
                self._overrun(lateness)
                if lateness > self.period_s:
                    if self.keep_time_base:  # drop the cycles whose start has passed
                        lost = min(int(lateness // self.period_s), count - k)
                        self.steps += lost
                        self.dropped_cycles += lost
                        k += lost
                        self.clock.now = self.time_of_step(self.steps)
                        wait = anchor + k * self.period_s - self._wall_clock()
                        if wait > 0:
                            self._sleep(wait)
                    else:
                        anchor = wall - k * self.period_s
            else:
                self._sleep(-lateness)
        new_overruns = self.overruns - overruns_before
        if new_overruns:
            logger.warning(
                "%d of %d steps overran the %.3f ms period (worst %.3f ms late)",
                new_overruns,
                done,
                self.period_s * 1e3,
                self.worst_overrun_s * 1e3,
            )
        return done

    def _overrun(self, lateness_s: float) -> None:
        if self.overruns == 0:
            logger.warning(
                "step %d at t=%.6f s overran the period by %.3f ms",
                self.steps - 1,
                self.time_of_step(self.steps - 1),
                lateness_s * 1e3,
            )
        self.overruns += 1
        self.worst_overrun_s = max(self.worst_overrun_s, lateness_s)
