import time

import pytest

from redundancy.rtc import (
    Clock,
    ComponentState,
    RealTimeExecutionContext,
    SteppedExecutionContext,
    connect,
)

from .helpers import Collector, Counter, Journal, Recorder


def test_steps_run_the_components_in_the_given_order() -> None:
    journal = Journal()
    components = [Recorder(name, journal) for name in ("c", "a", "b")]
    context = SteppedExecutionContext(components, period_s=0.01)
    context.activate()
    journal.entries.clear()
    context.step()
    context.step()
    assert journal.entries == ["c.on_execute", "a.on_execute", "b.on_execute"] * 2


def test_simulated_time_is_computed_not_accumulated() -> None:
    recorder = Recorder("r")
    context = SteppedExecutionContext([recorder], period_s=0.001, clock=Clock(2.0))
    context.activate()
    assert context.run(1.0) == 1000
    assert context.steps == 1000
    assert recorder.executed[0] == 2.0
    assert recorder.executed[-1] == 2.0 + 999 * 0.001
    assert context.now == 2.0 + 1000 * 0.001
    assert context.steps_in(0.003) == 3  # 0.003 / 0.001 is 2.9999999999999996


def test_stepped_runs_are_deterministic() -> None:
    def run_once() -> list[tuple[float, int]]:
        counter, collector = Counter("counter"), Collector("collector")
        connect(counter.count_out, collector.value_in)
        context = SteppedExecutionContext([counter, collector], period_s=0.002)
        context.activate()
        context.run(0.02)
        return collector.seen

    first = run_once()
    assert first == run_once()
    assert [value for _, value in first] == list(range(10))  # writer before reader: same cycle


def test_reader_before_writer_sees_the_previous_cycle() -> None:
    counter, collector = Counter("counter"), Collector("collector")
    connect(counter.count_out, collector.value_in)
    context = SteppedExecutionContext([collector, counter], period_s=0.001)
    context.activate()
    context.run(0.003)
    assert collector.seen == [(0.001, 0), (0.002, 1)]


def test_listeners_stop_and_deactivate() -> None:
    recorder = Recorder("r")
    context = SteppedExecutionContext([recorder], period_s=0.5)
    context.activate()
    times: list[float] = []

    def listen(now: float) -> None:
        times.append(now)
        if now >= 1.0:
            context.stop()

    context.add_step_listener(listen)
    assert context.run(10.0) == 3
    assert times == [0.0, 0.5, 1.0]
    context.deactivate()
    assert recorder.state is ComponentState.INACTIVE


def test_invalid_period() -> None:
    with pytest.raises(ValueError, match="period_s"):
        SteppedExecutionContext([], period_s=0.0)
    with pytest.raises(ValueError, match="twice"):
        recorder = Recorder("r")
        SteppedExecutionContext([recorder, recorder], period_s=0.1)


def test_real_time_context_keeps_the_period_roughly() -> None:
    recorder = Recorder("r")
    context = RealTimeExecutionContext([recorder], period_s=0.005)
    context.activate()
    start = time.perf_counter()
    assert context.run(0.05) == 10
    elapsed = time.perf_counter() - start
    assert elapsed >= 0.045
    assert elapsed < 2.0  # generous: the machine may be noisy
    assert recorder.executed == pytest.approx([k * 0.005 for k in range(10)])


def test_real_time_context_reports_overruns(caplog: pytest.LogCaptureFixture) -> None:
    wall = [0.0]
    slept: list[float] = []

    class Slow(Recorder):
        def on_execute(self, now: float) -> None:
            super().on_execute(now)
            wall[0] += 0.015 if now == pytest.approx(0.02) else 0.002  # step 2 takes 15 ms

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        wall[0] += seconds

    context = RealTimeExecutionContext(
        [Slow("slow")], period_s=0.01, wall_clock=lambda: wall[0], sleep=sleep
    )
    context.activate()
    with caplog.at_level("WARNING", logger="redundancy.rtc.execution"):
        assert context.run(0.05) == 5
    assert context.overruns == 1
    assert context.worst_overrun_s == pytest.approx(0.005)
    assert "1 of 5 steps overran" in caplog.text
    assert slept == pytest.approx([0.008, 0.008, 0.003, 0.008])  # catches up after the overrun


@pytest.mark.parametrize("keep", [True, False])
def test_a_context_that_keeps_its_time_base_drops_the_cycles_a_stall_missed(keep: bool) -> None:
    """A step 35 ms long at a 10 ms period: the two cycles whose whole period passed meanwhile
    are dropped and the next one runs (late by less than a period) on the original schedule,
    with ``now`` its own time; without ``keep_time_base`` the schedule restarts and simulated
    time falls behind the wall."""
    wall = [0.0]

    class Stall(Recorder):
        def on_execute(self, now: float) -> None:
            super().on_execute(now)
            wall[0] += 0.035 if len(self.executed) == 2 else 0.001

    def sleep(seconds: float) -> None:
        wall[0] += seconds

    stall = Stall("stall")
    context = RealTimeExecutionContext(
        [stall], period_s=0.01, wall_clock=lambda: wall[0], sleep=sleep, keep_time_base=keep
    )
    context.activate()
    context.run(0.1)
    if keep:
        assert stall.executed == pytest.approx([0.0, 0.01, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09])
        assert context.dropped_cycles == 2 and context.steps == 10
    else:
        assert stall.executed == pytest.approx([k * 0.01 for k in range(10)])
        assert context.dropped_cycles == 0
        assert wall[0] > 0.12  # the stall's time is lost: simulated time runs behind
