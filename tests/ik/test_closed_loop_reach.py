"""The closed loop on random reachable dual-arm targets (a seeded version of the reach
benchmark), and the joint-limit avoidance in the null space."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import redundancy as rd
from redundancy.apps.reach_trials import closed_loop_reach
from redundancy.solver.limit_avoidance import preferred_step, preferred_step_reference

# The default configuration (self-collision avoidance and the escape of algorithms §7.7 on), 30
# random reachable targets (collision-free, seed 0), 30 s each. Measured at commit time: see
# MEASURED; the floor allows one more miss than measured (docs/benchmarks.md: ≥ 99 % of 1000).
N_TARGETS = 30
MEASURED = {"smartpal5": 30, "tiago_dual": 30, "pr2": 30, "tiago_pro": 30}  # issue-11e
FLOOR = {name: (reached - 1) / N_TARGETS for name, reached in MEASURED.items()}

NO_COLLISION = rd.CoreConfig(collision_avoidance=False)


@pytest.mark.parametrize("name", rd.shipped_robots())
def test_seeded_random_targets_closed_loop_default_config(name: str) -> None:
    result = closed_loop_reach(rd.load_robot(name), N_TARGETS, seed=0, duration_s=30.0)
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


def _lockstep_pair(name: str, index: int) -> tuple[Any, np.ndarray, Any, Any, Any]:
    """Target ``index`` of seed 0 for robot ``name`` and, in mode 0 DUAL from home, a reference
    core driven by a closed loop and a compiled core to run beside it: (robot, target, ref,
    fast, loop)."""
    from redundancy.ik import random_targets

    from ..core.loop import dual_lockstep

    robot = rd.load_robot(name)
    _, poses = random_targets(robot, index + 1, seed=0)
    return (robot, poses[index], *dual_lockstep(robot))


def test_a_differential_base_escapes_by_turning_and_driving_in_lockstep() -> None:
    """TIAGo++ (no sideways steps), the default configuration (self-collision avoidance on):
    a target whose escape needs the base to move across its heading (it stalled before the
    turn-drive-turn attraction); reference (limits and velocities checked every cycle) and
    compiled agree, the q* taken is clear of self-collision, and the target is reached."""
    from redundancy.kinematics import Kinematics
    from redundancy.kinematics.collision import CollisionKinematics

    robot, target, ref, fast, loop = _lockstep_pair("tiago_dual", 20)
    heading_moves, flagged = 0.0, 0
    theta = robot.index("base_theta")
    for _ in range(2000):
        b = fast.execute(loop.q.copy(), target)
        before = loop.q[theta]
        a = loop.step(target)
        np.testing.assert_allclose(b.q_ref_out, a.q_ref_out, atol=1e-7, rtol=0)
        assert a.escaping == b.escaping
        if a.escaping:
            flagged += 1
            heading_moves += abs(float(a.q_ref_out[theta]) - before)
        if a.status_out[0] == 1.0:
            break
    assert a.status_out[0] == 1.0 and flagged > 0
    assert heading_moves > 30.0  # degrees: the base turned toward its direction of travel
    goal = ref.escape_goal
    assert goal is not None
    kin = Kinematics(robot)
    collision = CollisionKinematics(robot, kin.pin, 0.1)
    kin.update(goal * robot.to_si)
    collision.update_pinocchio(kin.data)
    assert collision.min_distance >= ref.config.collision_safe_distance + 0.01 - 1e-9


def test_an_escape_blocked_by_the_collision_constraint_detours_through_home_in_lockstep(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """PR2, the default configuration but for the path search (algorithms §7.7 item 5, off
    here: the detour is its fallback when no path is found): target 148 of seed 0, where the
    straight line to every q* runs a hand into the base (missed after 5 escapes before the
    detour of algorithms §7.7); the escape detours through the arms' home joints, reference
    (limits and velocities checked every cycle) and compiled agree, and the target is
    reached."""
    from redundancy.core import escape

    monkeypatch.setattr(escape, "PATH_SEARCHES", 0)

    _, target, ref, fast, loop = _lockstep_pair("pr2", 148)
    detoured = 0
    monitors = [core._escape for core in (ref, fast)]
    assert monitors[0] is not None and monitors[1] is not None
    for _ in range(3000):
        b = fast.execute(loop.q.copy(), target)
        a = loop.step(target)
        np.testing.assert_allclose(b.q_ref_out, a.q_ref_out, atol=1e-7, rtol=0)
        assert a.escaping == b.escaping and monitors[0].detouring == monitors[1].detouring
        detoured += int(monitors[0].detouring)
        if a.status_out[0] == 1.0:
            break
    assert a.status_out[0] == 1.0 and detoured > 0
