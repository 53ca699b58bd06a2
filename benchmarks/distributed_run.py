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
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .report import table

__all__ = ["section"]


def _cpu_s(pid: int) -> float | None:
    """User + system CPU seconds of a running process (``/proc/PID/stat``), None if gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(scenario: str) -> tuple[dict[str, Any], dict[str, float], Any, Any]:
    from redundancy.apps.session import RunOptions, run_scenario
    from redundancy.apps.session.distributed import DistributedRun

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

    with tempfile.TemporaryDirectory() as folder:
        distributed = run_scenario(
            RunOptions(
                scenario,
                out=Path(folder),
                video=False,
                plots=False,
                progress=False,
                distributed=True,
                supervise=sample,
            ),
            echo=lambda line: None,
        )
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


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.distributed_run",
        description="Real-time factor and overruns of 'redundancy run --distributed'.",
    )
    parser.add_argument("--quick", action="store_true", help="the short scenario")
    args = parser.parse_args(argv)
    section(args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
