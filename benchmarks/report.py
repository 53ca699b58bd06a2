"""Tables of the benchmark results: pipe tables, aligned for the terminal and valid Markdown."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from collections.abc import Callable, Sequence
from datetime import datetime
from importlib import metadata
from pathlib import Path

from ._timing import Stats

__all__ = ["cell", "environment", "table", "versions"]

PACKAGES = ("numpy", "pin", "numba", "pin-pink", "daqp", "mink", "mujoco")


def versions() -> dict[str, str]:
    """Installed versions of the packages the benchmarks use ("-" when missing)."""
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "-"
    return out


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as stream:
            for line in stream:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _commit() -> str:
    """The checked-out commit (read-only ``git rev-parse``), or "unknown"."""
    try:
        done = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
            cwd=Path(__file__).resolve().parent,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return done.stdout.strip() if done.returncode == 0 else "unknown"


def environment(argv: Sequence[str]) -> list[str]:
    """Lines saying when, how and where the figures were measured."""
    v = versions()
    command = " ".join(["python -m benchmarks", *argv])
    return [
        f"date: {datetime.now().astimezone():%Y-%m-%d %H:%M %Z}; command: `{command}`; "
        f"commit {_commit()} (plus any uncommitted changes)",
        f"machine: {platform.system()} {platform.machine()}, {_cpu_model()}, "
        f"{os.cpu_count()} logical CPUs (figures on a shared machine are noisy)",
        "versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
        f"executable: {sys.executable}",
    ]


def cell(stats: Stats | None) -> str:
    """``median (p90)`` in µs, or ``n/a``."""
    if stats is None:
        return "n/a"
    return f"{stats.median_us:.1f} ({stats.p90_us:.1f})"


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A pipe table with aligned columns (first column left-aligned, the others right)."""
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        parts = [
            str(c).ljust(w) if i == 0 else str(c).rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "| " + " | ".join(parts) + " |"

    rule = (
        "|"
        + "|".join(
            (":" + "-" * (w + 1)) if i == 0 else ("-" * (w + 1) + ":") for i, w in enumerate(widths)
        )
        + "|"
    )
    return [line(header), rule, *(line(r) for r in rows)]


def quick_main(
    prog: str, doc: str, section: Callable[..., object], argv: Sequence[str] | None
) -> int:
    """The command line of a benchmark whose only option is ``--quick`` (the short scenario,
    one run each): parse ``argv`` and run ``section(quick=...)``."""
    import argparse

    parser = argparse.ArgumentParser(prog=prog, description=doc.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="the short scenario, one run each")
    args = parser.parse_args(argv)
    section(quick=args.quick)
    return 0
