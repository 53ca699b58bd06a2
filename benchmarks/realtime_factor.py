"""Issue 4: real-time factor of the sample system (``redundancy run``) at a 1 ms period.

The default scenario, without video, in the stepped execution context (as fast as the machine
allows): real-time factor = simulated time / wall time of the stepping loop after the first
cycle (``summary.json``'s ``realtime_factor``; the first cycle carries one-off costs such as
loading the compiled core). Two configurations, interleaved run by run:

* **system** — the five components and the run's in-memory timeline (what the metrics need), no
  files (``RunOptions(out=None)``);
* **system + MCAP log** — as ``redundancy run default --no-video --period 0.001``: every port
  value of every cycle written to ``log.mcap`` (plots are drawn after the loop and not timed).

A third, separate run times each component's ``execute`` and each step listener
(``time.perf_counter`` around every call) to show where a cycle's time goes. The 10 ms figure
(the ``make demo`` period) is measured once for reference.

Run alone: ``python -m benchmarks.realtime_factor [--quick]``.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .report import quick_main, table

__all__ = ["GOAL", "section"]

GOAL = 3.0
"""Real-time factor wanted at a 1 ms period (issue 4)."""
PERIOD_S = 0.001


def _run(scenario: str, period_s: float, log: bool, setup: Any = None) -> dict[str, Any]:
    from redundancy.apps.session import RunOptions, run_scenario

    with tempfile.TemporaryDirectory() as folder:
        options = RunOptions(
            scenario=scenario,
            out=Path(folder) if log else None,
            period_s=period_s,
            video=False,
            log=log,
            plots=False,
            progress=False,
            setup=setup,
        )
        result = run_scenario(options, echo=lambda line: None)
    if result.status != 0:
        failed = [p.name for p in result.phases if not p.passed]
        raise RuntimeError(f"the run did not pass (status {result.status}): {failed}")
    return result.summary


def _breakdown(scenario: str) -> tuple[list[list[str]], int]:
    """µs per step of every component and step listener (one instrumented run)."""
    totals: dict[str, float] = defaultdict(float)

    def timed(name: str, fn: Callable[[float], None]) -> Callable[[float], None]:
        clock = time.perf_counter

        def call(now: float) -> None:
            t0 = clock()
            fn(now)
            totals[name] += clock() - t0

        return call

    def setup(system: Any, context: Any) -> None:
        for component in system.components:
            component.execute = timed(component.name, component.execute)
        listeners = context._listeners  # instrumentation only: wrap what is registered
        for k, listener in enumerate(listeners):
            label = type(listener).__name__
            if label == "function":
                label = listener.__qualname__.split(".")[-1]
            listeners[k] = timed(f"listener: {label}", listener)

    summary = _run(scenario, PERIOD_S, log=True, setup=setup)
    steps = int(summary["steps"])
    rows = [
        [name, f"{1e6 * seconds / steps:.1f}"]
        for name, seconds in sorted(totals.items(), key=lambda item: -item[1])
    ]
    rows.append(["total", f"{1e6 * sum(totals.values()) / steps:.1f}"])
    return rows, steps


def section(quick: bool = False) -> list[str]:
    """The issue-4 tables; printed as they are measured, returned as Markdown lines."""
    scenario = "short" if quick else "default"
    repeats = 1 if quick else 3
    lines = [
        f"### Issue 4 — real-time factor of the sample system ({scenario} scenario, "
        f"{PERIOD_S * 1e3:g} ms period, no video, {repeats} run(s) each, interleaved)",
        "",
    ]
    print("\n".join(lines), flush=True)
    _run("short", PERIOD_S, log=False)  # warm-up: compiled code, caches
    factors: dict[str, list[float]] = {"system": [], "system + MCAP log": []}
    walls: dict[str, list[float]] = {name: [] for name in factors}
    simulated = 0.0
    for _ in range(repeats):
        for name, log in (("system", False), ("system + MCAP log", True)):
            summary = _run(scenario, PERIOD_S, log)
            factors[name].append(float(summary["realtime_factor"]))
            walls[name].append(float(summary["wall_s"]))
            simulated = float(summary["simulated_s"])
    rows = []
    for name, values in factors.items():
        rows.append(
            [
                name,
                f"{simulated:.2f}",
                f"{statistics.median(walls[name]):.2f}",
                f"{statistics.median(values):.2f}×",
                f"{min(values):.2f}–{max(values):.2f}×",
                f"{PERIOD_S / statistics.median(values) * 1e6:.0f}",
            ]
        )
    header = ["configuration", "simulated s", "wall s (median)", "RTF (median)", "RTF range"]
    header.append("µs per step")
    out = [*table(header, rows), ""]
    best = statistics.median(factors["system"])
    logged = statistics.median(factors["system + MCAP log"])
    out.append(
        f"Goal real-time factor ≥ {GOAL:g} at {PERIOD_S * 1e3:g} ms: system "
        f"**{'met' if best >= GOAL else 'NOT met'}** ({best:.2f}×), with the MCAP log "
        f"**{'met' if logged >= GOAL else 'NOT met'}** ({logged:.2f}×)."
    )
    demo = _run(scenario, 0.01, log=True)
    out += [
        "",
        f"At the 10 ms period of `make demo` (with the log, no video): {demo['simulated_s']:.2f} s "
        f"simulated in {demo['wall_s']:.2f} s, {demo['realtime_factor']:.1f}× real time.",
        "",
    ]
    print("\n".join(out), flush=True)
    rows, steps = _breakdown(scenario)
    breakdown = [
        f"Where a 1 ms step goes (one instrumented run with the log, {steps} steps; the "
        "timers add about 1 µs per entry):",
        "",
        *table(["component or step listener", "µs per step"], rows),
    ]
    print("\n".join(breakdown), flush=True)
    return [*lines, *out, *breakdown]


def main(argv: Sequence[str] | None = None) -> int:
    return quick_main("python -m benchmarks.realtime_factor", __doc__, section, argv)


if __name__ == "__main__":
    sys.exit(main())
