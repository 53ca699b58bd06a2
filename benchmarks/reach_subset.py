"""The closed-loop reach (:func:`~redundancy.apps.reach_trials.closed_loop_reach`'s loop) on a
slice of the seeded targets: ``python -m benchmarks.reach_subset ROBOT LO HI [SEED [K,K,…]]``
runs the targets LO..HI-1 of ``random_targets(robot, HI, SEED)`` (the first targets of the
``redundancy reach`` set for the same seed) — only the listed indices K when given — with the
default :class:`CoreConfig` and prints the misses (index, worst hand error [mm, degree],
escapes) and the count reached."""

from __future__ import annotations

import sys
import time

import numpy as np

import redundancy as rd
from redundancy.apps.reach_trials import _hand_errors
from redundancy.core.core import RedundancySolutionCore
from redundancy.core.types import Mode, RightLeft
from redundancy.ik.targets import random_targets


def main(argv: list[str]) -> None:
    name, lo, hi = argv[0], int(argv[1]), int(argv[2])
    seed = int(argv[3]) if len(argv) > 3 else 0
    only = [int(k) for k in argv[4].split(",")] if len(argv) > 4 else list(range(lo, hi))
    robot = rd.load_robot(name)
    _, poses = random_targets(robot, hi, seed)
    home = robot.home_port()
    reached, t0 = 0, time.perf_counter()
    for k in only:
        core = RedundancySolutionCore(period=0.01, robot=robot)
        core.select_mode(Mode.CP, RightLeft.DUAL, False)
        q, out = home.copy(), None
        for _ in range(3000):
            out = core.execute(q, poses[k])
            if out.q_ref_out is None:
                raise RuntimeError(f"target {k}: {out.error}")
            if out.status_out[0] == 1.0:
                reached += 1
                break
            q = out.q_ref_out
        else:
            assert out is not None
            mm, deg = _hand_errors(np.asarray(out.xyzR_out), poses[k])
            escapes = core._escape.escapes if hasattr(core, "_escape") else -1
            print(f"{name} miss {k}: {mm:.1f} mm {deg:.2f} deg, escapes {escapes}", flush=True)
    dt = time.perf_counter() - t0
    which = f"{lo}..{hi - 1}" if len(argv) <= 4 else argv[4]
    print(f"{name} targets {which} seed {seed}: reached {reached}/{len(only)} ({dt:.0f} s)")


if __name__ == "__main__":
    main(sys.argv[1:])
