"""Issue 11: the reach benchmark (TRAC-IK's protocol) — the closed loop and ``rd.solve_ik`` on
random reachable targets, on every shipped robot.

``python -m benchmarks.reach [--robot R] [--n N] [--ik-n M] [--seed S] [--duration S]`` is
``redundancy reach`` (:mod:`redundancy.apps.reach`, :mod:`redundancy.ik.reach`): N closed-loop
dual-arm targets (default 100; the issue's protocol: ``--n 1000``), M solve_ik targets per type
(default 10·N; the issue's: 10,000). Not a test: figures in docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from redundancy.apps import reach


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.reach", description=reach.HELP)
    reach.configure(parser)
    return reach.run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
