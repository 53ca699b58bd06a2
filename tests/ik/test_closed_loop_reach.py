"""The closed loop on random reachable dual-arm targets (a seeded version of the reach
benchmark), and the joint-limit avoidance in the null space."""

from __future__ import annotations

import numpy as np
import pytest

import redundancy as rd
from redundancy.ik.reach import closed_loop_reach
from redundancy.solver.limit_avoidance import preferred_step, preferred_step_reference

# measured at commit time (seed 0, 30 s each, the escape of algorithms §7.7 on: 20/20 on every
# robot; docs/benchmarks.md): the floor the suite holds (one miss of 20 allowed). The targets
# are TRAC-IK's (joint limits only, not collision-checked), so the self-collision avoidance of
# §14 is off here: with it, targets inside its safe distance are out of reach (issue 11b).
FLOOR = {"smartpal5": 0.95, "tiago_dual": 0.95, "pr2": 0.95, "tiago_pro": 0.95}


NO_COLLISION = rd.CoreConfig(collision_avoidance=False)  # TRAC-IK's targets: see FLOOR


@pytest.mark.parametrize("name", rd.shipped_robots())
def test_seeded_random_targets_closed_loop(name: str) -> None:
    config = rd.CoreConfig(collision_avoidance=False)
    result = closed_loop_reach(rd.load_robot(name), 20, seed=0, duration_s=30.0, config=config)
    assert result.rate >= FLOOR[name], (result.rate, result.final_mm[~result.reached])
    assert np.all(result.final_mm[result.reached] <= 0.1)


def test_the_preferred_step_is_zero_away_from_the_limits_and_inward_near_them() -> None:
    x = np.array([0.0, 0.95, -0.95, 0.5, 1.2, 0.0])
    free = np.array([True, True, True, True, True, False])
    lower, upper = -np.ones(6), np.ones(6)
    lower[3], upper[3] = -np.inf, np.inf
    x[5] = 0.99
    step = np.full(6, 0.01)
    p = preferred_step_reference(x, free, lower, upper, step, 0.1, 0.3)
    assert p[0] == 0.0 and p[3] == 0.0 and p[5] == 0.0  # far, unbounded, not free
    assert p[1] < 0.0 < p[2] and abs(p[1] + p[2]) < 1e-15  # inward, symmetric
    assert p[4] == pytest.approx(-0.003)  # outside the range: full gain inward
    compiled = np.zeros(6)
    preferred_step(x, free.astype(np.int64), lower, upper, step, 0.1, 0.3, compiled)
    np.testing.assert_array_equal(compiled, p)
    assert not preferred_step_reference(x, free, lower, upper, step, 0.0, 0.3).any()


@pytest.mark.parametrize("name", ["smartpal5", "tiago_dual"])
def test_limit_avoidance_on_both_implementations_agree_and_keep_the_guarantees(name: str) -> None:
    from redundancy.ik import random_targets

    from ..core.loop import ClosedLoop

    robot = rd.load_robot(name)
    config = rd.CoreConfig(limit_margin=0.1, limit_gain=0.3)
    ref = rd.RedundancySolutionCore(robot=robot, config=config, implementation="reference")
    fast = rd.RedundancySolutionCore(robot=robot, config=config)
    loop = ClosedLoop(ref, robot.home_port())  # checks limits and velocities every cycle
    _, poses = random_targets(robot, 1, seed=2)
    moved = False
    for _ in range(150):
        q = loop.q.copy()
        b = fast.execute(q, poses[0])
        a = loop.step(poses[0])
        np.testing.assert_allclose(b.q_ref_out, a.q_ref_out, atol=1e-7, rtol=0)
        moved |= bool(np.any(a.q_ref_out != q))
    assert moved
    # at rest near a limit the null-space motion leaves the hands where they are
    out = ref.current_values(loop.q)
    assert out is not None
    hold = rd.RedundancySolutionCore(robot=robot, config=config)
    start = loop.q.copy()
    for _ in range(50):
        step = hold.execute(start, out[0])
        start = np.asarray(step.q_ref_out)
    after = hold.current_values(start)
    assert after is not None
    assert np.abs(after[0] - out[0])[[0, 1, 2, 12, 13, 14]].max() <= 0.1  # mm


def _run(core: rd.RedundancySolutionCore, target: np.ndarray, cycles: int) -> tuple[bool, int]:
    q = core.robot.home_port()
    escapes, was = 0, False
    for _ in range(cycles):
        out = core.execute(q, target)
        assert out.q_ref_out is not None
        escapes += int(core.escaping and not was)
        was = core.escaping
        if out.status_out[0] == 1.0:
            return True, escapes
        q = out.q_ref_out
    return False, escapes


def test_a_stall_without_the_escape_is_reached_with_it_and_both_implementations_agree() -> None:
    from redundancy.ik import random_targets

    from ..core.loop import ClosedLoop

    robot = rd.load_robot("smartpal5")
    _, poses = random_targets(robot, 20, seed=0)
    target = poses[0]  # stalls at J4/J6/J7 limits with σmin/σmax ≈ 0 (docs/benchmarks.md)
    off = rd.RedundancySolutionCore(
        robot=robot, config=rd.CoreConfig(escape=False, collision_avoidance=False)
    )
    assert _run(off, target, 3000) == (False, 0)
    reached, escapes = _run(
        rd.RedundancySolutionCore(robot=robot, config=NO_COLLISION), target, 3000
    )
    assert reached and escapes >= 1
    # the escape in lockstep: reference (limits and velocities checked every cycle) and compiled
    ref = rd.RedundancySolutionCore(robot=robot, config=NO_COLLISION, implementation="reference")
    fast = rd.RedundancySolutionCore(robot=robot, config=NO_COLLISION)
    for core in (ref, fast):
        core.select_mode(rd.Mode.CP, rd.RightLeft.DUAL, False)
    loop = ClosedLoop(ref, robot.home_port())
    flagged = 0
    for _ in range(1500):
        b = fast.execute(loop.q.copy(), target)
        a = loop.step(target)
        np.testing.assert_allclose(b.q_ref_out, a.q_ref_out, atol=1e-7, rtol=0)
        assert a.escaping == b.escaping
        flagged += int(a.escaping)
        if a.status_out[0] == 1.0:
            break
    assert flagged > 0 and a.status_out[0] == 1.0
    # at rest on the target: no escape, the hands stay
    start = loop.q.copy()
    for _ in range(100):
        out = fast.execute(start, target)
        assert not fast.escaping and out.status_out[0] == 1.0
        start = np.asarray(out.q_ref_out)


def test_a_new_target_cancels_the_escape() -> None:
    from redundancy.ik import random_targets

    robot = rd.load_robot("smartpal5")
    _, poses = random_targets(robot, 20, seed=0)
    core = rd.RedundancySolutionCore(robot=robot, config=NO_COLLISION)
    q = robot.home_port()
    for _ in range(3000):
        q = np.asarray(core.execute(q, poses[0]).q_ref_out)
        if core.escaping:
            break
    assert core.escaping
    out = core.execute(q, poses[3])
    assert out.escaping is False and not core.escaping  # cancelled before the cycle
