"""Issue 5: real-time factor of the distributed sample system (``run --distributed``).

Five ``redundancy component`` processes over Cyclone DDS on loopback, each stepping in real
time at the 10 ms period in its slot (``docs/dds.md``), observed by this process. A distributed
run is paced by the wall clock, so its real-time factor is 1 by construction as long as every
process keeps up; what is measured is whether they do:

* **real-time factor**: simulated time (the core's cycles × period) over the wall time from the
  core's first cycle to the planner's end (``summary.json``);
* **overruns**: steps that ended after the next one should have started, per process, and the
  worst lateness (each process's closing log line);
* **launch**: wall time from the launch to the core's first cycle (process start, imports,
  warm-up, discovery, the start barrier);
* **CPU**: user + system CPU time of the five processes over the run's wall time (their sum;
  the machine has 2 cores), from ``/proc/PID/stat`` sampled just before they stop;
* the phase results, against an in-process run of the same scenario.

Run alone: ``python -m benchmarks.distributed_run [--quick]`` (``--quick``: the short scenario).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .report import table

if TYPE_CHECKING:
    from redundancy.apps.session.supervision import DistributedRun

__all__ = ["section"]


def _cpu_s(pid: int) -> float | None:
    """User + system CPU seconds of a running process (``/proc/PID/stat``), None if gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _distributed_run(
    scenario: str, period_s: float | None, supervise: Callable[[DistributedRun], None]
) -> Any:
    """``scenario`` distributed (outputs into a scratch folder: no video, no plots), with
    ``supervise`` called after every poll; the RunResult."""
    from redundancy.apps.session import RunOptions, run_scenario

    with tempfile.TemporaryDirectory() as folder:
        return run_scenario(
            RunOptions(
                scenario,
                out=Path(folder),
                period_s=period_s,
                video=False,
                plots=False,
                progress=False,
                distributed=True,
                supervise=supervise,
            ),
            echo=lambda line: None,
        )


def measure(scenario: str) -> tuple[dict[str, Any], dict[str, float], Any, Any]:
    from redundancy.apps.session import RunOptions, run_scenario

    cpu: dict[str, float] = {}
    last = [0.0]

    def sample(run: DistributedRun) -> None:  # the last sample before the processes stop
        now = time.monotonic()
        if now - last[0] < 0.25:
            return
        last[0] = now
        for name, process in run.processes.items():
            value = _cpu_s(process.pid)
            if value is not None:
                cpu[name] = value

    distributed = _distributed_run(scenario, None, sample)
    inproc = run_scenario(
        RunOptions(scenario, out=None, video=False, log=False, plots=False, progress=False),
        echo=lambda line: None,
    )
    return distributed.summary, cpu, distributed, inproc


def section(quick: bool = False) -> list[str]:
    """The Markdown section (also printed)."""
    scenario = "short" if quick else "default"
    summary, cpu, distributed, inproc = measure(scenario)
    stats = summary.get("process_stats", {})
    wall = float(summary["wall_s"]) or 1.0
    rows = [
        [
            name,
            str(s["steps"]),
            str(s["overruns"]),
            f"{s['worst_overrun_ms']:.1f}",
            f"{100 * cpu[name] / (wall + summary['launch_s']):.0f} %" if name in cpu else "–",
        ]
        for name, s in stats.items()
    ]
    same = [
        mine.passed == theirs.passed
        for mine, theirs in zip(distributed.phases, inproc.phases, strict=True)
    ]
    worst_hold = max(
        (abs((m.max_hold_drift_mm or 0.0) - (t.max_hold_drift_mm or 0.0)))
        for m, t in zip(distributed.phases, inproc.phases, strict=True)
    )
    lines = [
        f"### Issue 5 — the distributed sample system (`{scenario}` scenario, 5 processes)",
        "",
        f"Real-time factor {summary['realtime_factor']} ({summary['simulated_s']:.2f} s "
        f"simulated in {summary['wall_s']:.2f} s of wall time, paced by the wall clock); "
        f"launch to the core's first cycle {summary['launch_s']:.2f} s; "
        f"{sum(p.passed for p in distributed.phases)}/{len(distributed.phases)} phases passed "
        f"(in-process {sum(p.passed for p in inproc.phases)}/{len(inproc.phases)}; the same "
        f"verdict in {sum(same)}/{len(same)} phases; held-hand drifts differ by at most "
        f"{worst_hold * 1e3:.1f} µm); {summary['stale_cycles']} stale core cycles.",
        "",
        *table(
            ["process", "steps", "overruns", "worst overrun ms", "CPU (of one core)"],
            rows,
        ),
        "",
        "CPU is user + system time over launch + run (from `/proc`); imports and warm-up are "
        "included.",
    ]
    print("\n".join(lines), flush=True)
    return lines


REALTIME_PERIOD_S = 0.001
"""The period of the issue-13 real-time check."""
REALTIME_CYCLES = 10_000
"""Cycles the issue-13 check wants without an overrun."""


def measure_realtime(
    scenario: str, period_s: float
) -> tuple[dict[str, Any], dict[str, tuple[float, float]], float]:
    """A distributed run at ``period_s``; per process (and this supervising process,
    ``"supervisor"``) the CPU seconds and wall seconds of the stepping window: from the first
    poll that saw the simulator's ``q_cur_out`` (the processes stepping) to the last poll before
    they stop."""

    first: dict[str, tuple[float, float]] = {}
    last: dict[str, tuple[float, float]] = {}
    polled = [0.0]

    def sample(run: DistributedRun) -> None:
        now = time.monotonic()
        if not run.simulator_q or now - polled[0] < 0.2:
            return
        polled[0] = now
        for name, process in run.processes.items():
            value = _cpu_s(process.pid)
            if value is not None:
                first.setdefault(name, (now, value))
                last[name] = (now, value)
        mine = time.process_time()
        first.setdefault("supervisor", (now, mine))
        last["supervisor"] = (now, mine)

    load = os.getloadavg()[0]
    result = _distributed_run(scenario, period_s, sample)
    window = {
        name: (last[name][1] - first[name][1], last[name][0] - first[name][0])
        for name in last
        if name in first
    }
    return result.summary, window, load


def realtime_section(quick: bool = False) -> list[str]:
    """Issue 13: the distributed system at a 1 ms period: each process's CPU share, per-cycle
    cost and overruns (also printed)."""
    scenario = "short" if quick else "default"
    period = REALTIME_PERIOD_S
    summary, window, load = measure_realtime(scenario, period)
    stats = summary.get("process_stats", {})
    rows = []
    budget_us = period * 1e6
    verdicts: list[str] = []
    for name in [*stats, "supervisor"]:
        cpu, wall = window.get(name, (0.0, 0.0))
        share = cpu / wall if wall > 0 else float("nan")
        s = stats.get(name)
        rows.append(
            [
                name if name != "supervisor" else "supervisor (observes every port, this process)",
                str(s["steps"]) if s else "–",
                str(s["overruns"]) if s else "–",
                f"{s['worst_overrun_ms']:.1f}" if s else "–",
                str(s.get("dropped_cycles", "–")) if s else "–",
                f"{100 * share:.0f} %",
                f"{share * budget_us:.0f}",
            ]
        )
        if s and s["overruns"]:
            verdicts.append(
                f"`{name}`: {s['overruns']} overruns in {s['steps']} steps, worst "
                f"{s['worst_overrun_ms']:.1f} ms, {share * budget_us:.0f} µs of CPU per cycle"
            )
    total = sum(c / w for c, w in window.values() if w > 0)
    from redundancy.apps.session.distributed import SAMPLE_SLOTS

    starts = sorted(SAMPLE_SLOTS.values())
    width = {  # each process's slot: from its start to the next one's (wrapping) [µs]
        kind: ((starts[(starts.index(f) + 1) % len(starts)] - f) % 1.0 or 1.0) * budget_us
        for kind, f in SAMPLE_SLOTS.items()
    }
    over_slot = [
        f"`{name}` {window[name][0] / window[name][1] * budget_us:.0f} µs in a "
        f"{width[name]:.0f} µs slot"
        for name in stats
        if name in window
        and name in width
        and window[name][1] > 0
        and window[name][0] / window[name][1] * budget_us > width[name]
    ]
    slots_text = ", ".join(f"{k} {v:.0f} µs" for k, v in width.items())
    cpus = os.cpu_count() or 1
    steps = max((int(s["steps"]) for s in stats.values()), default=0)
    overruns = int(summary.get("overruns", 0))
    kept = overruns == 0 and steps >= REALTIME_CYCLES
    lines = [
        f"### Issue 13 — the distributed system at a {period * 1e3:g} ms period "
        f"(`{scenario}` scenario, 5 processes, load average {load:.2f} at the start)",
        "",
        *table(
            [
                "process",
                "steps",
                "overruns",
                "worst overrun ms",
                "dropped cycles",
                "CPU share (of one core)",
                "CPU µs per cycle",
            ],
            rows,
        ),
        "",
        f"CPU share: user + system time over the wall time of the stepping window (from the "
        f"first poll that saw the simulator's output to the last before the processes stop, "
        f"`/proc/PID/stat`); per cycle: that share × the {budget_us:.0f} µs period. All "
        f"processes together: {100 * total:.0f} % of one core ({cpus} logical CPUs). Real-time "
        f"factor {summary['realtime_factor']}; {summary.get('stale_cycles', 0)} stale core "
        f"cycles; {sum(p['passed'] for p in summary.get('phases', []))}/"
        f"{len(summary.get('phases', []))} phases passed. Each process steps in its slot "
        f"of the period (`--align`, `SAMPLE_SLOTS`: {slots_text}), and its outputs must cross "
        "a DDS hop (≈ 0.12 ms median over loopback, issue 5) before the next process's slot: "
        + (
            "CPU per cycle above the slot: " + ", ".join(over_slot) + "."
            if over_slot
            else "every process's CPU per cycle fits its slot."
        ),
        "",
        f"Goal: real time kept with no overrun in {REALTIME_CYCLES} cycles at "
        f"{period * 1e3:g} ms: **{'met' if kept else 'NOT met'}** ({overruns} overruns in "
        f"{steps} steps"
        + ("" if steps >= REALTIME_CYCLES else f"; fewer than {REALTIME_CYCLES} cycles run")
        + ")."
        + (
            " Where it is not kept: "
            + "; ".join(verdicts)
            + (
                f". Together the processes need {100 * total:.0f} % of one core on a machine "
                f"of {cpus} shared with other work: a process misses its slot when it is not "
                "scheduled in time, not only when its own cycle is too long."
            )
            if verdicts
            else ""
        ),
    ]
    print("\n".join(lines), flush=True)
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.distributed_run",
        description="Real-time factor and overruns of 'redundancy run --distributed'.",
    )
    parser.add_argument("--quick", action="store_true", help="the short scenario")
    parser.add_argument(
        "--realtime", action="store_true", help="only the issue-13 check at a 1 ms period"
    )
    args = parser.parse_args(argv)
    if not args.realtime:
        section(args.quick)
    realtime_section(args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
