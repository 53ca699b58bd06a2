"""The injected jitter model: seeded, with the documented events, in both contexts."""

from __future__ import annotations

import itertools

import pytest

from redundancy.rtc import Clock, JitterModel, RealTimeExecutionContext, SteppedExecutionContext

from .helpers import Recorder


def _run(model: JitterModel | None, steps: int = 2000) -> tuple[list[float], dict[str, int]]:
    recorder = Recorder("r")
    context = SteppedExecutionContext([recorder], period_s=0.01, clock=Clock(1.0))
    context.set_jitter(model)
    context.activate()
    for _ in range(steps):
        context.step()
    return recorder.executed, context.jitter_counts().get("r", {})


def test_a_seed_gives_the_same_cycles_and_another_seed_others() -> None:
    model = JitterModel(seed=3, late=0.1, skip=0.05, double=0.05, overrun=0.02)
    first, counts = _run(model)
    again, _ = _run(model)
    other, _ = _run(JitterModel(seed=4, late=0.1, skip=0.05, double=0.05, overrun=0.02))
    assert first == again and first != other
    assert all(counts[kind] > 0 for kind in ("late", "skip", "double", "overrun", "lost"))


def test_the_events_happen_at_their_rates_and_cycles_run_at_their_due_times() -> None:
    steps = 20000
    executed, counts = _run(JitterModel(seed=1, late=0.1, skip=0.02, double=0.02), steps)
    drawn = sum(counts[k] for k in ("on_time", "late", "skip", "double", "overrun"))
    assert drawn + counts["caught_up"] == steps
    assert counts["late"] == pytest.approx(0.1 * drawn, rel=0.1)
    assert counts["skip"] == pytest.approx(0.02 * drawn, rel=0.2)
    assert counts["double"] == pytest.approx(0.02 * drawn, rel=0.2)
    due = [round((t - 1.0) / 0.01) for t in executed]
    assert all(b >= a for a, b in itertools.pairwise(due))  # in order, never back
    assert len(due) == steps - counts["skip"] + counts["double"]  # late cycles all caught up
    assert len(set(due)) == steps - counts["skip"]


def test_a_late_cycle_runs_with_the_ones_it_held_up() -> None:
    executed, counts = _run(JitterModel(seed=5, late=1.0, late_periods=(2, 2)), 9)
    due = [round((t - 1.0) / 0.01) for t in executed]
    # cycle 0 waits 2 periods, then 0, 1, 2 run at step 2; cycle 3 again …
    assert due == [0, 1, 2, 3, 4, 5, 6, 7, 8]
    assert counts["late"] == 3


def test_an_overrun_loses_the_cycles_it_spans() -> None:
    executed, counts = _run(JitterModel(seed=5, overrun=1.0, overrun_periods=(3, 3)), 12)
    due = [round((t - 1.0) / 0.01) for t in executed]
    assert due == [0, 4, 8]
    assert counts["overrun"] == 3 and counts["lost"] == 9


def test_only_the_named_components_jitter() -> None:
    a, b = Recorder("a"), Recorder("b")
    context = SteppedExecutionContext([a, b], period_s=0.01)
    context.set_jitter(JitterModel(seed=1, skip=0.5, only=frozenset({"b"})))
    context.activate()
    for _ in range(100):
        context.step()
    assert len(a.executed) == 100 and 20 < len(b.executed) < 80
    assert set(context.jitter_counts()) == {"b"}


def test_the_real_time_context_takes_the_same_model() -> None:
    recorder = Recorder("r")
    wall = [0.0]

    def sleep(seconds: float) -> None:
        wall[0] += seconds

    context = RealTimeExecutionContext(
        [recorder], period_s=0.01, wall_clock=lambda: wall[0], sleep=sleep
    )
    context.set_jitter(JitterModel(seed=5, overrun=1.0, overrun_periods=(3, 3)))
    context.activate()
    assert context.run(0.12) == 12
    assert recorder.executed == pytest.approx([0.0, 0.04, 0.08])


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("late=0.1:1-3,skip=0.02,double=0.02,seed=7", JitterModel(7, 0.1, (1, 3), 0.02, 0.02)),
        (
            "overrun=0.01:2-5, only=A+B",
            JitterModel(overrun=0.01, overrun_periods=(2, 5), only=frozenset({"A", "B"})),
        ),
        ("", JitterModel()),
    ],
)
def test_the_text_form_round_trips(text: str, expected: JitterModel) -> None:
    model = JitterModel.parse(text)
    assert model == expected
    assert JitterModel.parse(model.to_text()) == model


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("late=2", "in \\[0, 1\\]"),
        ("late=0.6,skip=0.6", "more than 1"),
        ("late=0.1:3-1", "low ≤ high"),
        ("late=0.1:x", "low-high"),
        ("jump=0.1", "unknown key 'jump'"),
        ("skip=lots", "not a number"),
        ("skip", "key=value"),
    ],
)
def test_a_bad_text_is_refused_with_a_clear_message(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        JitterModel.parse(text)
