"""``python -m benchmarks [--quick] [--markdown FILE]``: the benchmarks of issues 2–5 and 13.

Prints the tables (nothing is written unless ``--markdown FILE`` is given). See
``docs/benchmarks.md``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import (
    collision_cycle,
    dds_latency,
    distributed_run,
    fuzz_run,
    kinematics_update,
    lean_step,
    realtime_factor,
)
from ._timing import Call, Contender, Stats, interleaved
from .bare_step import make_bare_step
from .core_cycle import CoreLoop
from .report import cell, environment, table
from .scenarios import SCENARIOS, Motion

CYCLE_OVER_BARE_GOAL = 1.5  # a whole cycle within 1.5× the bare step
PINK_OVER_CYCLE_GOAL = 4.0  # at least 4× faster than pink's step


@dataclass(frozen=True)
class Budget:
    """How many calls: ``rounds × block`` timed per contender after ``warmup``."""

    kin_rounds: int
    kin_block: int
    kin_warmup: int
    cycle_rounds: int
    cycle_block: int
    cycle_warmup: int


FULL = Budget(
    kin_rounds=50, kin_block=400, kin_warmup=2000, cycle_rounds=60, cycle_block=50, cycle_warmup=100
)
QUICK = Budget(
    kin_rounds=10, kin_block=200, kin_warmup=500, cycle_rounds=8, cycle_block=40, cycle_warmup=40
)


def _verdict(met: bool) -> str:
    return "met" if met else "NOT met"


def _reference(
    factory: Callable[[Motion], Contender], motion: Motion, notes: list[str], label: str
) -> Contender | None:
    try:
        return factory(motion)
    except ImportError as exc:
        note = f"{label}: not installed ({exc.name}); install the `[bench]` extra"
        if note not in notes:
            notes.append(note)
        return None


def kinematics_section(budget: Budget) -> list[str]:
    stats = kinematics_update.run(budget.kin_rounds, budget.kin_block, budget.kin_warmup)
    upd, pin_ = stats["update"], stats["pinocchio"]
    n = upd.n
    rows = [
        [
            "`Kinematics.update` (poses, 2 Jacobians 6×18, 2 ψ + Jacobians, r(q) + Jacobian)",
            f"{upd.median_us:.1f}",
            f"{upd.p90_us:.1f}",
        ],
        [
            "`pinocchio.computeJointJacobians`, same reduced model and q (Pinocchio's share)",
            f"{pin_.median_us:.1f}",
            f"{pin_.p90_us:.1f}",
        ],
        [
            "the library's own part (difference of the medians)",
            f"{upd.median_us - pin_.median_us:.1f}",
            "",
        ],
    ]
    met = upd.median_us <= kinematics_update.GOAL_US
    return [
        f"### Issue 2 — kinematics at one configuration ({n} calls each, interleaved)",
        "",
        *table(["measurement", "median µs", "p90 µs"], rows),
        "",
        f"Goal `Kinematics.update` ≤ {kinematics_update.GOAL_US:g} µs (median): "
        f"**{_verdict(met)}** ({upd.median_us:.1f} µs).",
    ]


def cycle_section(budget: Budget) -> list[str]:
    from .mink_step import MinkLoop
    from .pink_step import PinkLoop

    notes: list[str] = []
    rows: list[list[str]] = []
    checks: list[list[str]] = []
    verdicts: list[str] = []
    n = 0
    for sc in SCENARIOS:
        motion = Motion(sc)
        contenders: dict[str, Contender] = {
            "execute": CoreLoop(motion),
            "bare": Call(make_bare_step()),
        }
        for name, factory, label in (
            ("pink", PinkLoop, "pink"),
            ("mink", MinkLoop, "mink"),
        ):
            c = _reference(factory, motion, notes, label)
            if c is not None:
                contenders[name] = c
        stats = interleaved(
            contenders,
            rounds=budget.cycle_rounds,
            block=budget.cycle_block,
            warmup=budget.cycle_warmup,
        )
        n = stats["execute"].n
        cyc, bare = stats["execute"], stats["bare"]
        pink: Stats | None = stats.get("pink")
        mink: Stats | None = stats.get("mink")
        over_bare = cyc.median_us / bare.median_us
        ok_bare = over_bare <= CYCLE_OVER_BARE_GOAL
        pink_ratio = pink.median_us / cyc.median_us if pink is not None else None
        ok_pink = pink_ratio is not None and pink_ratio >= PINK_OVER_CYCLE_GOAL
        rows.append(
            [
                sc.key,
                cell(cyc),
                cell(bare),
                cell(pink),
                cell(mink),
                f"{over_bare:.2f}× {_verdict(ok_bare)}",
                f"{pink_ratio:.2f}× {_verdict(ok_pink)}" if pink_ratio is not None else "n/a",
                f"{mink.median_us / cyc.median_us:.2f}×" if mink is not None else "n/a",
            ]
        )
        verdicts.append(
            f"- `{sc.key}` ({sc.title}): cycle/bare {over_bare:.2f}× "
            f"(goal ≤ {CYCLE_OVER_BARE_GOAL:g}: {_verdict(ok_bare)}); "
            + (
                f"pink/cycle {pink_ratio:.2f}× (goal ≥ {PINK_OVER_CYCLE_GOAL:g}: "
                f"{_verdict(ok_pink)})"
                if pink_ratio is not None
                else "pink not measured (goal not assessed)"
            )
        )
        check = [sc.key]
        for name in ("execute", "pink", "mink"):
            c = contenders.get(name)
            errors = getattr(c, "errors_mm", None)
            check.append(f"{1e3 * float(np.median(errors)):.2f}" if errors else "n/a")
        core = contenders["execute"]
        assert isinstance(core, CoreLoop)
        check.append(f"{float(np.median(core.conditions)):.3f}")
        checks.append(check)
    header = [
        "scenario",
        "execute",
        "bare DLS 12×18",
        "pink + DAQP",
        "mink + DAQP",
        f"cycle / bare (goal ≤ {CYCLE_OVER_BARE_GOAL:g})",
        f"pink / cycle (goal ≥ {PINK_OVER_CYCLE_GOAL:g})",
        "mink / cycle",
    ]
    lines = [
        f"### Issue 3 — one control cycle in closed loop ({n} cycles each, interleaved)",
        "",
        "Median (p90) in µs per call.",
        "",
        *table(header, rows),
        "",
        *verdicts,
        "",
        "Same tasks solved: median position error of the pose each step reached against the "
        "targets it was computed for [µm] (worst controlled hand; held hands included), and the "
        "core's median σmin/σmax (`status_out[1]`):",
        "",
        *table(["scenario", "execute µm", "pink µm", "mink µm", "core σmin/σmax"], checks),
    ]
    if notes:
        lines += ["", *(f"Note: {note}." for note in notes)]
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks",
        description="Benchmarks of issue 2 (kinematics) and issue 3 (control cycle vs a bare "
        "DLS step, pink and mink). Prints tables; writes nothing unless --markdown is given.",
    )
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    parser.add_argument(
        "--markdown", metavar="FILE", type=Path, help="also write the tables to FILE (Markdown)"
    )
    args = parser.parse_args(args_list)
    budget = QUICK if args.quick else FULL
    lines = [
        "## Benchmark results",
        "",
        *(f"- {line}" for line in environment(args_list)),
        "- timing: `time.perf_counter_ns` around each call, garbage collector off, after "
        "warm-up; contenders interleaved in blocks",
        "",
    ]
    print("\n".join(lines), flush=True)
    section = kinematics_section(budget)
    print("\n".join(section) + "\n", flush=True)
    lines += [*section, ""]
    section = cycle_section(budget)
    print("\n".join(section), flush=True)
    lines += section
    section = collision_cycle.section(quick=args.quick)
    print("\n" + "\n".join(section), flush=True)
    lines += ["", *section]
    lines += ["", *realtime_factor.section(quick=args.quick)]  # prints as it measures
    lines += ["", *dds_latency.section(quick=args.quick)]  # prints as it measures
    lines += ["", *distributed_run.section(quick=args.quick)]  # prints as it measures
    lines += ["", *lean_step.section(quick=args.quick)]  # prints as it measures
    lines += ["", *distributed_run.realtime_section(quick=args.quick)]  # prints as it measures
    lines += ["", *fuzz_run.section(quick=args.quick)]  # prints as it measures
    if args.markdown is not None:
        args.markdown.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
