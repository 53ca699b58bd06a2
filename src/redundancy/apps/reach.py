"""``redundancy reach``: the reach benchmark (TRAC-IK's protocol) on one robot or all.

Random reachable targets — the control-point poses of random configurations within the joint
limits, vehicle at the origin — are sent to (1) the core's closed loop (mode 0 DUAL, every
redundant axis, from ``home``, 30 s of control at 10 ms) and (2) ``rd.solve_ik`` (one hand and
both, from ``home``). The table gives the share reached, the time, and solve_ik's median time in
control cycles of the same robot measured in the same run. See ``docs/benchmarks.md``.

Only the standard library is imported at module level (``redundancy --help`` stays fast).
"""

from __future__ import annotations

import argparse
import sys
import time

from redundancy.apps.arguments import add_robot_option

__all__ = ["DESCRIPTION", "HELP", "NAME", "configure", "run"]

NAME = "reach"
HELP = "how many random reachable targets the closed loop and solve_ik reach (benchmark)"
DESCRIPTION = """\
The reach benchmark (TRAC-IK's protocol): N random reachable targets (control-point poses of
random configurations within the joint limits, vehicle at the origin) for the closed loop of the
core (mode 0 DUAL, every redundant axis selected, from home, up to --duration s of control;
reached: both hands within 0.1 mm / 0.01°) and 10·N for rd.solve_ik (right hand, and both hands;
solved: within 1e-6 m / 1e-5 rad, every joint within its limits), with solve_ik's median time in
control cycles of the same robot timed in the same run. Goals: closed loop ≥ 99 %, solve_ik
≥ 99.9 % and median ≤ 20 cycles."""

LOOP_GOAL, IK_GOAL, CYCLES_GOAL = 0.99, 0.999, 20.0


def configure(parser: argparse.ArgumentParser) -> None:
    add_robot_option(parser, None, "default: every shipped robot")
    parser.add_argument(
        "--n", type=int, default=100, help="closed-loop targets (solve_ik: 10·N; default 100)"
    )
    parser.add_argument("--ik-n", type=int, default=None, help="solve_ik targets (default 10·N)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the targets (default 0)")
    parser.add_argument(
        "--duration", type=float, default=30.0, help="closed-loop control time per target [s]"
    )
    parser.add_argument("--no-loop", action="store_true", help="skip the closed loop")


def run(args: argparse.Namespace) -> int:
    if args.n < 0 or (args.ik_n is not None and args.ik_n < 0) or args.duration <= 0:
        print("redundancy reach: --n and --ik-n must be ≥ 0, --duration > 0", file=sys.stderr)
        return 2
    import redundancy as rd
    from redundancy.apps.reach_trials import closed_loop_reach, ik_reach

    names = [args.robot] if args.robot else list(rd.shipped_robots())
    ik_n = args.ik_n if args.ik_n is not None else 10 * args.n
    rows: list[list[str]] = []
    for name in names:
        robot = rd.load_robot(name)
        if not args.no_loop and args.n > 0:
            t0 = time.perf_counter()
            loop = closed_loop_reach(robot, args.n, args.seed, args.duration)
            wall = time.perf_counter() - t0
            goal = "met" if loop.rate >= LOOP_GOAL else "not met"
            reached = loop.cycles[loop.reached]
            median_s = float(reached.size and sorted(reached)[reached.size // 2]) * loop.period
            rows.append([
                robot.name, "closed loop DUAL", f"{int(loop.reached.sum())}/{args.n}",
                f"{100 * loop.rate:.1f} % ({goal}, ≥ 99 %)",
                f"median {median_s:.2f} s of control to converge; "
                f"cycle {loop.cycle_s * 1e6:.0f} µs",
                f"{wall:.0f} s",
            ])  # fmt: skip
            print(" | ".join(rows[-1]), flush=True)
        for type_ in (rd.RightLeft.RIGHT, rd.RightLeft.DUAL):
            if ik_n <= 0:
                break
            t0 = time.perf_counter()
            ik = ik_reach(robot, ik_n, type_, args.seed)
            wall = time.perf_counter() - t0
            median = float(sorted(ik.times)[ik.times.size // 2])
            cycles = median / ik.cycle_s if ik.cycle_s > 0 else float("inf")
            goal = "met" if ik.rate >= IK_GOAL else "not met"
            time_goal = "met" if cycles <= CYCLES_GOAL else "not met"
            rows.append([
                robot.name, f"solve_ik {type_.name}", f"{int(ik.solved.sum())}/{ik_n}",
                f"{100 * ik.rate:.2f} % ({goal}, ≥ 99.9 %)",
                f"median {median * 1e6:.0f} µs = {cycles:.1f} cycles of {ik.cycle_s * 1e6:.0f} µs "
                f"({time_goal}, ≤ 20); restarts mean {ik.restarts.mean():.2f}",
                f"{wall:.0f} s",
            ])  # fmt: skip
            print(" | ".join(rows[-1]), flush=True)
    print()
    header = ["robot", "what", "reached", "rate", "time", "wall"]
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    return 0
