"""``python -m benchmarks.follow_rule``: the cost of the reference-continuity rule.

The kernel ``core.lead.follow_base`` alone, on a core's own command buffer, at a 10 ms and a
1 ms period (11 and 101 stored commands), for a sample equal to a stored command (a steady
delay: found by the row scan) and for one between them (the envelope pass), against the whole
core cycle timed in the same run, interleaved (docs/algorithms.md §1.1).
"""

from __future__ import annotations

from functools import partial

import numpy as np

import redundancy as rd
from redundancy.core.lead import FOLLOWING, follow_base, remember

from ._timing import Call, interleaved

IDENTITY24 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] * 2


def _loop(period: float) -> tuple[rd.RedundancySolutionCore, list[np.ndarray], np.ndarray]:
    """A core after 30 cycles of a 2-cycle loop toward a far target (still moving)."""
    core = rd.RedundancySolutionCore(period=period)
    q0 = np.zeros(core.robot.n_slots)
    for arm in ("right", "left"):  # elbows bent, arms a little forward
        s = core.robot.arm_slots(arm)
        q0[s[0]], q0[s[1]], q0[s[3]] = 20.0, -10.0, 60.0
    first = core.execute(q0, IDENTITY24)
    assert first.xyzR_out is not None
    goal = np.asarray(first.xyzR_out).copy()
    goal[0] += 200.0
    goal[2] += 150.0
    commands = [np.asarray(q0, dtype=float)]
    for _ in range(30):  # still on the way
        out = core.execute(commands[-2] if len(commands) > 1 else commands[-1], goal)
        assert out.q_ref_out is not None
        commands.append(np.asarray(out.q_ref_out))
    return core, commands, goal


def main() -> None:
    print("| period | stored commands | sample | follow_base median µs | core cycle median µs |")
    print("|---|---|---|---|---|")
    for period in (0.01, 0.001):
        core, commands, goal = _loop(period)
        history, state = core._history, core._history_state
        active, slack, base = core._active_slots, core._follow_slack, core._base
        rows = history.shape[0]
        for q in commands[-rows:]:
            remember(q, history, state, active)
        samples = {
            "a stored command (lag 2)": commands[-2],
            "between two commands": 0.5 * (commands[-3] + commands[-4]),
        }
        for label, sample in samples.items():
            kernel = Call(partial(follow_base, sample, history, state, active, 1e-6, slack, base))
            assert follow_base(sample, history, state, active, 1e-6, slack, base) == FOLLOWING
            probe = rd.RedundancySolutionCore(period=period)
            cycle = Call(partial(probe.execute, commands[-2], goal))
            stats = interleaved(
                {"kernel": kernel, "cycle": cycle}, rounds=30, block=200, warmup=200
            )
            print(
                f"| {period * 1e3:g} ms | {rows} | {label} | {stats['kernel'].median_us:.2f} | "
                f"{stats['cycle'].median_us:.1f} |"
            )


if __name__ == "__main__":
    main()
