"""The cost of the escape's path search (algorithms §7.7 item 5): ``python -m
benchmarks.escape_path_cost ROBOT LO HI [SEED]`` runs the closed loop of
:mod:`benchmarks.reach_subset` on the targets LO..HI-1 of ``random_targets(robot, HI, SEED)``
and records every call of :meth:`EscapePathPlanner.plan` (the straight-line check at an
escape's start, and the searches): configurations checked, whether the straight line was clear,
the waypoints found, and its wall time (after a warm-up call: compiled kernels loaded). Prints
the count, the median and largest of each, and the per-configuration time."""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np

import redundancy as rd
from redundancy.core import escape_path
from redundancy.core.core import RedundancySolutionCore
from redundancy.core.types import Mode, RightLeft
from redundancy.ik.targets import random_targets


def main(argv: list[str]) -> None:
    name, lo, hi = argv[0], int(argv[1]), int(argv[2])
    seed = int(argv[3]) if len(argv) > 3 else 0
    robot = rd.load_robot(name)
    _, poses = random_targets(robot, hi, seed)
    calls: list[tuple[int, bool, int, float]] = []  # checks, direct, waypoints, seconds
    plan = escape_path.EscapePathPlanner.plan

    def timed(self: escape_path.EscapePathPlanner, *args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        result = plan(self, *args, **kwargs)
        dt = time.perf_counter() - t0
        n = 0 if result.waypoints is None else len(result.waypoints)
        calls.append((result.checks, result.direct, n, dt))
        return result

    warm = escape_path.EscapePathPlanner(robot)  # load the compiled kernels
    x = robot.home_port() * robot.to_si
    start = x[list(robot.active)]
    warm.plan(x, start, start, np.ones(robot.n_active, bool), start - 1, start + 1, 0.03, 0)
    escape_path.EscapePathPlanner.plan = timed  # type: ignore[method-assign]
    for k in range(lo, hi):
        core = RedundancySolutionCore(period=0.01, robot=robot)
        core.select_mode(Mode.CP, RightLeft.DUAL, False)
        q = robot.home_port()
        for _ in range(3000):
            out = core.execute(q, poses[k])
            if out.status_out[0] == 1.0 or out.q_ref_out is None:
                break
            q = out.q_ref_out
    checks = np.array([c[0] for c in calls])
    direct = np.array([c[1] for c in calls])
    seconds = np.array([c[3] for c in calls])
    found = np.array([c[2] > 0 for c in calls])
    print(f"{name} targets {lo}..{hi - 1}: {len(calls)} calls, {int(direct.sum())} lines clear")
    for label, mask in (("straight clear", direct), ("searched", ~direct)):
        if mask.any():
            print(
                f"  {label}: {int(mask.sum())} (found {int(found[mask].sum())}), checks median "
                f"{np.median(checks[mask]):.0f} max {checks[mask].max()}, time median "
                f"{1e3 * np.median(seconds[mask]):.1f} ms max {1e3 * seconds[mask].max():.1f} ms"
            )
    if checks.sum() > 0:
        print(f"  per configuration checked: {1e6 * seconds.sum() / checks.sum():.1f} µs")


if __name__ == "__main__":
    main(sys.argv[1:])
