"""The escape's path around the body (algorithms §7.7 item 5, ``core/escape_path.py``): a
collision-free joint-space path from the configuration at a stall to q*, searched when the
straight line runs the robot into itself, followed leg by leg by both implementations."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import redundancy as rd
from redundancy.core import escape
from redundancy.core.escape_path import CHECK_BUDGET, EscapePathPlanner
from redundancy.ik import random_targets
from redundancy.kinematics import Kinematics
from redundancy.kinematics.collision import CollisionKinematics

from ..core.loop import dual_lockstep

# PR2, seed 0, target 124: missed before the path search (3 escapes, each straight line and the
# detour through home blocked by a gripper against base_link); reached with it (a path of 2 legs)
ROBOT, TARGET = "pr2", 124


def _target() -> tuple[rd.RobotDescription, np.ndarray]:
    robot = rd.load_robot(ROBOT)
    _, poses = random_targets(robot, TARGET + 1, seed=0)
    return robot, poses[TARGET]


def _run(core: rd.RedundancySolutionCore, target: np.ndarray, cycles: int) -> bool:
    q = core.robot.home_port()
    for _ in range(cycles):
        out = core.execute(q, target)
        assert out.q_ref_out is not None
        if out.status_out[0] == 1.0:
            return True
        q = out.q_ref_out
    return False


def _dense_min_distance(
    robot: rd.RobotDescription, legs: list[np.ndarray], x0: np.ndarray
) -> float:
    """The smallest self-collision distance [m] along the polyline ``legs`` (active, SI), each
    leg sampled at 4× the search's resolution, with Pinocchio's kinematics (not the search's
    compiled kernels)."""
    kin = Kinematics(robot)
    collision = CollisionKinematics(robot, kin.pin, 0.1)
    active = list(robot.active)
    x = x0.copy()
    worst = np.inf
    for a, b in itertools.pairwise(legs):
        n = int(np.ceil(np.max(np.abs(b - a)) / 0.005)) + 1
        for t in np.linspace(0.0, 1.0, n):
            x[active] = a + t * (b - a)
            kin.update(x)
            collision.update_pinocchio(kin.data)
            worst = min(worst, collision.min_distance)
    return float(worst)


def test_a_target_blocked_on_every_straight_line_is_reached_along_a_path_in_lockstep(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    robot, target = _target()
    with monkeypatch.context() as m:  # without the path search: missed in 30 s
        m.setattr(escape, "PATH_SEARCHES", 0)
        assert not _run(rd.RedundancySolutionCore(robot=robot), target, 3000)
    ref, fast, loop = dual_lockstep(robot)
    monitors = [core._escape for core in (ref, fast)]
    assert monitors[0] is not None and monitors[1] is not None
    legs_seen = 0
    for _ in range(3000):
        q = loop.q.copy()
        b = fast.execute(q, target)
        a = loop.step(target)
        np.testing.assert_allclose(b.q_ref_out, a.q_ref_out, atol=1e-7, rtol=0)
        assert a.escaping == b.escaping
        assert len(monitors[0]._legs) == len(monitors[1]._legs)
        legs_seen = max(legs_seen, len(monitors[0]._legs))
        if a.status_out[0] == 1.0:
            break
    assert a.status_out[0] == 1.0
    path = monitors[0].last_path
    assert path is not None and path.waypoints is not None and not path.direct
    assert legs_seen >= 1  # an intermediate waypoint was followed
    assert 0 < path.checks <= CHECK_BUDGET
    other = monitors[1].last_path
    assert other is not None and other.waypoints is not None
    for p_ref, p_fast in zip(path.waypoints, other.waypoints, strict=True):
        np.testing.assert_allclose(p_ref, p_fast, atol=1e-7, rtol=0)  # the same search in both


def test_the_path_search_is_deterministic_clear_of_the_body_and_bounded() -> None:
    """The search from the configuration where the first escape for PR2's target 124 starts:
    the straight line to q* is blocked; the path found keeps the collision shapes apart (checked
    densely with Pinocchio), is the same for the same seed, and a zero budget finds none."""
    robot, target = _target()
    core = rd.RedundancySolutionCore(robot=robot)
    monitor = core._escape
    assert monitor is not None
    q = robot.home_port()
    while monitor.last_path is None:  # the search starts from the command of its cycle
        q = np.asarray(core.execute(q, target).q_ref_out)
    goal = monitor._final.copy()
    start = core._active_in_original(q)
    x_virtual = q * robot.to_si  # the vehicle at home: O
    planned = core.plan.free.astype(bool)
    planned[list(core._vehicle)] = False
    threshold = core.config.collision_safe_distance + escape.CLEARANCE_MARGIN
    planner = EscapePathPlanner(robot)
    args = (x_virtual, start, goal, planned, core.plan.lower, core.plan.upper, threshold)
    first = planner.plan(*args, seed=3)
    again = planner.plan(*args, seed=3)
    assert first.waypoints is not None and not first.direct
    assert again.waypoints is not None and first.checks == again.checks
    for a, b in zip(first.waypoints, again.waypoints, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(first.waypoints[-1], goal)
    legs = [start, *first.waypoints]
    for leg in first.waypoints:  # the search moves the planned coordinates only
        np.testing.assert_array_equal(leg[~planned], goal[~planned])
    # the straight line comes closer than the search allows; the path keeps above d_safe
    assert _dense_min_distance(robot, [start, goal], x_virtual) < threshold
    assert _dense_min_distance(robot, legs, x_virtual) >= core.config.collision_safe_distance
    none = planner.plan(*args, seed=3, budget=0)
    assert none.waypoints is None and none.checks == 0
