"""Issue 9: the compiled core cycle on every shipped robot and a synthetic fixed-base one.

``python -m benchmarks.robot_cycles``: each robot from its ``home``, both hands chasing moving
targets (mode CP, DUAL) in closed loop; the median ``execute`` time of 5 × 1000 cycles, the
smallest of the 5 medians reported (a shared machine's noise only adds). Not a test: a figure.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from tests.model.robot_files import synthetic_robot, write_robot  # run from the repository root

import redundancy as rd

IDENTITY24 = np.tile(np.r_[0.0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], 2)


def robots() -> dict[str, rd.RobotDescription]:
    """The shipped robots and the tests' synthetic fixed-base robot."""
    found = {name: rd.load_robot(name) for name in rd.shipped_robots()}
    found["synthetic"] = rd.load_robot(write_robot(Path(tempfile.mkdtemp()), synthetic_robot()))
    return found


def cycle_us(robot: rd.RobotDescription, rounds: int = 5, cycles: int = 1000) -> list[float]:
    """The median execute() time [µs] of each round."""
    core = rd.RedundancySolutionCore(period=0.01, robot=robot)
    q = robot.home_port()
    start = np.asarray(
        rd.RedundancySolutionCore(0.01, robot=robot).execute(q, IDENTITY24).xyzR_out, dtype=float
    )
    goal = start.copy()
    goal[0] += 100.0
    goal[14] -= 80.0
    for _ in range(200):  # warm-up: numba's cache load, first calls
        q = np.asarray(core.execute(q, goal).q_ref_out)
    medians = []
    for _ in range(rounds):
        times = []
        for k in range(cycles):
            target = goal.copy()
            target[0] += 50.0 * np.sin(k / 50)
            target[13] += 40.0 * np.cos(k / 60)
            t0 = time.perf_counter()
            out = core.execute(q, target)
            times.append(time.perf_counter() - t0)
            q = np.asarray(out.q_ref_out)
        medians.append(float(np.median(times)) * 1e6)
    return medians


def main() -> int:
    for name, robot in robots().items():
        medians = cycle_us(robot)
        print(
            f"{name:10s} {robot.base_kind:12s} n_active={robot.n_active:2d}  "
            f"execute {min(medians):6.1f} µs (min of {len(medians)} medians: "
            f"{', '.join(f'{m:.1f}' for m in medians)})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
