"""Small components for the rtc tests: no robot, just counters and journals."""

from __future__ import annotations

from typing import Any

from redundancy.rtc import (
    Component,
    ComponentRegistry,
    Parameter,
    RequiredService,
    in_port,
    out_port,
)


class Counter(Component):
    """Writes 0, 1, 2, … on ``count_out``, one per cycle, stamped with ``now``."""

    start = Parameter(int, 0, "first value written")
    count_out = out_port(int)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.next_value = 0

    def on_activated(self) -> None:
        self.next_value = self.start

    def on_execute(self, now: float) -> None:
        self.count_out.write(self.next_value, now)
        self.next_value += 1


class Collector(Component):
    """Reads ``value_in`` each cycle and keeps (now, value) of every sample it reads."""

    value_in = in_port(int)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.seen: list[tuple[float, int]] = []

    def on_execute(self, now: float) -> None:
        for sample in self.value_in.read_all():
            self.seen.append((now, sample.value))


class Journal:
    """A shared list of ``"name.callback"`` strings, to observe call order across components."""

    def __init__(self) -> None:
        self.entries: list[str] = []


class Recorder(Component):
    """Appends every lifecycle callback to a journal; raises in on_execute when told to."""

    gain = Parameter(float, 1.0, "a gain, dimensionless")
    enabled = Parameter(bool, True, "whether it does anything")
    label = Parameter(str, "recorder", "free text")
    weights = Parameter(tuple, (1.0, 1.0), "weights, dimensionless")

    def __init__(self, name: str, journal: Journal | None = None) -> None:
        super().__init__(name)
        self.journal = journal if journal is not None else Journal()
        self.fail_at: float | None = None
        self.fail_reset = False
        self.executed: list[float] = []
        self.errors_seen: list[float] = []

    def _note(self, callback: str) -> None:
        self.journal.entries.append(f"{self.name}.{callback}")

    def on_initialize(self) -> None:
        self._note("on_initialize")

    def on_activated(self) -> None:
        self._note("on_activated")

    def on_execute(self, now: float) -> None:
        self._note("on_execute")
        if self.fail_at is not None and now >= self.fail_at:
            raise RuntimeError(f"boom at {now:.3f}")
        self.executed.append(now)

    def on_deactivated(self) -> None:
        self._note("on_deactivated")

    def on_error(self, now: float) -> None:
        self._note("on_error")
        self.errors_seen.append(now)

    def on_reset(self) -> None:
        self._note("on_reset")
        if self.fail_reset:
            raise RuntimeError("reset failed")
        self.fail_at = None


class Calculator:
    """A provided-interface implementation (interface name "Calculator")."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple[Any, ...]]] = []

    def add(self, a: float, b: float) -> float:
        self.calls.append(("add", (a, b)))
        return a + b

    def fail(self) -> None:
        raise ValueError("provider failed")


class CalculatorServer(Component):
    """Provides ``calc`` (Calculator)."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.implementation = Calculator()
        self.calc = self.add_provided_service("calc", "Calculator", self.implementation)


class CalculatorClient(Component):
    """Requires ``calc`` (Calculator) and calls add(now, 1) every cycle."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.calc: RequiredService[Calculator] = self.add_required_service("calc", "Calculator")
        self.results: list[float] = []

    def on_execute(self, now: float) -> None:
        self.results.append(self.calc.proxy.add(now, 1.0))


class OtherServer(Component):
    """Provides ``calc`` under another interface name."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.calc = self.add_provided_service("calc", "Other", object())


class FloatSink(Component):
    """An in-port of float, to provoke value-type mismatches."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.value_in = self.add_in_port("value_in", float)


class BrokenInit(Component):
    def on_initialize(self) -> None:
        raise OSError("model file missing")


def make_registry() -> ComponentRegistry:
    registry = ComponentRegistry()
    for cls in (
        Counter,
        Collector,
        Recorder,
        CalculatorServer,
        CalculatorClient,
        OtherServer,
        FloatSink,
        BrokenInit,
    ):
        registry.register(cls)
    return registry
