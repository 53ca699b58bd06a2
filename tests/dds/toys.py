# ruff: noqa: N802 - the provider's methods carry the IDL operation names
"""Small components for the DDS tests (registered on import; ``--import tests.dds.toys``).

``ToySource`` writes ``[k, now]`` on ``value_out`` every cycle (k counts its cycles), reads
``echo_in`` and, once an echo has arrived, calls ``cfg.select_mode(1, LEFT, True)`` once and
then writes ``[ReturnID.id, calls]`` on ``status_out`` every cycle. ``ToyRelay`` writes
``value_in``'s newest data followed by its age [s] on ``value_out`` and provides ``cfg``
(``RedundancyConfig``), answering every operation with ``ReturnID(0, repr(arguments))``.
"""

from __future__ import annotations

from typing import Any

import redundancy.components.config_codec  # noqa: F401  (RedundancyConfig over DDS)
from redundancy.core.types import ReturnID, RightLeft
from redundancy.rtc import Component, Parameter, TimedDoubleSeq, register_component


class RecordingConfig:
    """A ``RedundancyConfig`` provider that records its calls and echoes their arguments."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple[Any, ...]]] = []

    def _record(self, operation: str, *args: Any) -> ReturnID:
        self.calls.append((operation, args))
        return ReturnID(0, repr(args))

    def resetOriginalFrame(self) -> ReturnID:
        return self._record("resetOriginalFrame")

    def selectMode(self, mode: int, type: int, isHoldOtherArm: bool) -> ReturnID:
        return self._record("selectMode", mode, type, isHoldOtherArm)

    def selectRedundancy(self, redundancy: Any) -> ReturnID:
        return self._record("selectRedundancy", redundancy)

    def setControlPointOffset(self, type: int, offset: Any) -> ReturnID:
        return self._record("setControlPointOffset", type, offset)

    def setRedundantAxesLimit(self, limit: Any) -> ReturnID:
        return self._record("setRedundantAxesLimit", limit)


@register_component("ToySource")
class ToySource(Component):
    gain = Parameter(float, 1.0, "multiplies k in value_out")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.value_out = self.add_out_port("value_out", TimedDoubleSeq)
        self.status_out = self.add_out_port("status_out", TimedDoubleSeq)
        self.echo_in = self.add_in_port("echo_in", TimedDoubleSeq)
        self.cfg = self.add_required_service("cfg", "RedundancyConfig")
        self.k = 0
        self.reply: ReturnID | None = None

    def on_execute(self, now: float) -> None:
        self.k += 1
        self.value_out.write(TimedDoubleSeq(now, [self.gain * self.k, now]), now)
        if self.echo_in.latest is not None and self.reply is None:
            self.reply = self.cfg.call("select_mode", 1, RightLeft.LEFT, True)
        if self.reply is not None:
            self.status_out.write(TimedDoubleSeq(now, [float(self.reply.id), 1.0]), now)


@register_component("ToyRelay")
class ToyRelay(Component):
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.value_in = self.add_in_port("value_in", TimedDoubleSeq)
        self.value_out = self.add_out_port("value_out", TimedDoubleSeq)
        self.recorder = RecordingConfig()
        self.cfg = self.add_provided_service("cfg", "RedundancyConfig", self.recorder)

    def on_execute(self, now: float) -> None:
        sample = self.value_in.read()
        if sample is not None:
            data = [*sample.value.data, self.value_in.age(now)]
            self.value_out.write(TimedDoubleSeq(now, data), now)
