"""Issue 12: the fuzzed closed loop of the core, 10⁶ cycles (10⁴ with ``--quick``).

The fuzzer of ``tests/core/fuzz.py`` (the suite runs 10⁴ cycles of it): random modes, service
calls with good and bad arguments, corrupted port data (NaN, ±Inf, ±1e300, values beyond their
plausible range, wrong lengths, rotations that are not rotations) and plausible but odd
measurements (a slot beyond its joint range, a jump, a loop delay), every hard guarantee checked
every cycle. The table gives the counts and every violation found (there should be none).

Run alone: ``python -m benchmarks.fuzz_run [--quick] [--cycles N] [--seed S]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from .report import table

__all__ = ["section"]

CYCLES = 1_000_000
QUICK_CYCLES = 10_000


def section(quick: bool = False, cycles: int | None = None, seed: int = 12) -> list[str]:
    """The issue-12 table; printed when measured, returned as Markdown lines."""
    from tests.core.fuzz import CoreFuzzer

    import redundancy as rd

    n = cycles if cycles is not None else (QUICK_CYCLES if quick else CYCLES)
    core = rd.RedundancySolutionCore(period=0.01)  # the compiled core
    fuzzer = CoreFuzzer(core, seed=seed)
    start = time.perf_counter()
    report = fuzzer.run(n)
    wall = time.perf_counter() - start
    rows = [
        ["cycles", f"{report.cycles}"],
        ["cycles with corrupted inputs (all must be rejected)", f"{report.corrupted}"],
        ["cycles rejected", f"{report.rejected}"],
        ["plausible but odd measurements (must be accepted)", f"{report.odd_measurements}"],
        ["service calls (refused: bad arguments)", f"{report.service_calls} "
         f"({report.refused_calls})"],
        ["violations of the guarantees", f"{len(report.violations)}"],
        ["wall time [s] (fuzzer included)", f"{wall:.1f}"],
    ]  # fmt: skip
    lines = [
        f"### Issue 12 — fuzzed closed loop of the compiled core ({n} cycles, seed {seed})",
        "",
        *table(["measurement", "value"], rows),
    ]
    if report.violations:
        lines += ["", "Violations (first 20):", "", *(f"- {v}" for v in report.violations)]
    print("\n".join(lines), flush=True)
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.fuzz_run")
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_CYCLES} cycles")
    parser.add_argument("--cycles", type=int, default=None, help=f"default {CYCLES}")
    parser.add_argument("--seed", type=int, default=12)
    args = parser.parse_args(argv)
    lines = section(quick=args.quick, cycles=args.cycles, seed=args.seed)
    return 1 if any(line.startswith("- cycle") for line in lines) else 0


if __name__ == "__main__":
    sys.exit(main())
