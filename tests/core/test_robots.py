"""The core on every shipped robot and on a synthetic fixed-base one (6-joint arms on a 3-axis
torso, tests/model/robot_files.py): the motion functions in closed loop (the numbers of issue
3: 0.1 mm / 0.01°), every guarantee of the harness every cycle (joint limits, velocity caps,
pass-through slots untouched, a differential base's no-sideways rule), both implementations in
lockstep, and the named service forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import redundancy as rd

from ..robots import robot_named
from .loop import DT, ClosedLoop, displaced, pose_error

ROBOTS = ("smartpal5", "tiago_dual", "pr2", "tiago_pro", "synthetic")
IDENTITY24 = np.tile(np.r_[0.0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], 2)


_robot = robot_named


def _start(core: rd.RedundancySolutionCore) -> tuple[ClosedLoop, np.ndarray]:
    """The closed loop from home, and the hands' poses there (read from another core: a cycle
    of ``core`` itself would command a motion the loop then does not start from)."""
    loop = ClosedLoop(core, core.robot.home_port())
    probe = rd.RedundancySolutionCore(DT, robot=core.robot)
    out = probe.execute(loop.q, IDENTITY24)
    assert out.xyzR_out is not None
    return loop, np.asarray(out.xyzR_out, dtype=float)


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
@pytest.mark.parametrize("name", ROBOTS)
def test_both_hands_reach_their_targets(name: str, implementation: str) -> None:
    core = rd.RedundancySolutionCore(DT, robot=_robot(name), implementation=implementation)
    loop, start = _start(core)
    goal = start.copy()
    goal[:12] = displaced(start[:12], np.array([80.0, -40.0, -60.0]), np.array([0.0, 0.0, 10.0]))
    goal[12:] = displaced(start[12:], np.array([60.0, 30.0, 40.0]), np.array([10.0, 0.0, 0.0]))
    assert core.select_mode(rd.Mode.CP, rd.RightLeft.DUAL, False).ok
    for _ in range(400):
        loop.step(goal)
    for a in range(2):
        mm, deg = pose_error(loop.hand(a), goal[12 * a : 12 * a + 12])
        assert mm < 0.1 and deg < 0.01, (a, mm, deg)
    assert loop.record.status[-1][0] == 1.0


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
def test_a_differential_base_reaches_a_target_beside_it_without_a_sideways_step(
    implementation: str,
) -> None:
    robot = _robot("tiago_dual")
    core = rd.RedundancySolutionCore(DT, robot=robot, implementation=implementation)
    loop, start = _start(core)
    goal = start.copy()
    goal[1] -= 400.0  # both hands 0.4 m to the right: the base helps (it drives and turns)
    goal[13] -= 400.0
    for _ in range(600):
        loop.step(goal)
    for a in range(2):
        mm, deg = pose_error(loop.hand(a), goal[12 * a : 12 * a + 12])
        assert mm < 0.1 and deg < 0.01, (a, mm, deg)
    assert len(loop.lateral) == 600 and max(loop.lateral) <= 1e-6
    x, theta = loop.q[robot.index("base_x")], loop.q[robot.index("base_theta")]
    assert x > 50.0 and abs(theta) > 0.1, "the base drove forward and turned"


def test_a_holonomic_base_does_step_sideways() -> None:
    """The same target on TIAGo Pro (mecanum): the base moves sideways (the rule is TIAGo++'s)."""
    robot = _robot("tiago_pro")
    core = rd.RedundancySolutionCore(DT, robot=robot)
    loop, start = _start(core)
    goal = start.copy()
    goal[1] -= 400.0
    goal[13] -= 400.0
    lateral = []
    for _ in range(50):
        q = loop.q.copy()
        loop.step(goal)
        dx, dy = (loop.q - q)[[robot.index("base_x"), robot.index("base_y")]]
        theta = math.radians(q[robot.index("base_theta")])
        lateral.append(abs(-math.sin(theta) * dx + math.cos(theta) * dy))
    assert max(lateral) > 0.1


# the largest drift of a held hand while the other moves [mm]: issue 3's 0.5 mm on every robot.
# (Before the reference-continuity rule of docs/algorithms.md §1.1 the first full-speed cycle of
# TIAGo++ and the synthetic robot drifted 0.70 / 1.00 mm; now every robot stays below 0.01 mm.)
MOVING_DRIFT = 0.5


@pytest.mark.parametrize("name", ROBOTS)
def test_hold_of_the_other_arm(name: str) -> None:
    core = rd.RedundancySolutionCore(DT, robot=_robot(name))
    loop, start = _start(core)
    assert core.select_mode(rd.Mode.CP, rd.RightLeft.RIGHT, True).ok
    goal = start.copy()
    goal[:12] = displaced(start[:12], np.array([100.0, 50.0, 50.0]), np.zeros(3))
    for _ in range(300):
        loop.step(goal)
        assert pose_error(loop.hand(1), start[12:])[0] <= MOVING_DRIFT
    mm, deg = pose_error(loop.hand(0), goal[:12])
    assert mm < 0.1 and deg < 0.01
    mm, deg = pose_error(loop.hand(1), start[12:])
    assert mm <= 0.1 and deg <= 0.01, ("held at rest", mm, deg)


@pytest.mark.parametrize("name", ROBOTS)
def test_redundant_axes_move_with_the_hands_held(name: str) -> None:
    """Mode 1 (REDUNDANT): the redundant axes follow their targets, the hands stay."""
    robot = _robot(name)
    core = rd.RedundancySolutionCore(DT, robot=robot)
    loop, start = _start(core)
    assert core.select_mode(rd.Mode.REDUNDANT, rd.RightLeft.DUAL, False).ok
    out = core.execute(loop.q, start)
    assert out.redun_cur_out is not None
    goal = np.asarray(out.redun_cur_out, dtype=float).copy()
    moved = {}
    for axis in robot.redundant:
        if axis.arm is not None:
            moved[axis.name] = 10.0  # deg of elbow angle
        elif axis.name in robot.redundant_coordinates:
            moved[axis.name] = 30.0 if axis.unit == "mm" else 3.0
    if robot.base_kind == "differential":  # a target it can reach: straight ahead
        moved[robot.base_names[1]] = moved[robot.base_names[2]] = 0.0
    if robot.base_kind == "fixed":  # 6-joint arms holding their hands: no elbow freedom
        moved = {n: v for n, v in moved.items() if not n.endswith("_elbow")}
    for name_, delta in moved.items():
        goal[robot.redundant_index(name_)] += delta
    for _ in range(500):
        loop.step(start, goal)
        for a in range(2):
            assert pose_error(loop.hand(a), start[12 * a : 12 * a + 12])[0] <= 0.5, a
    for a in range(2):
        mm, deg = pose_error(loop.hand(a), start[12 * a : 12 * a + 12])
        assert mm <= 0.1 and deg <= 0.01, ("held at rest", a, mm, deg)
    reached = loop.record.redun[-1]
    for name_ in moved:
        k = robot.redundant_index(name_)
        tol = 0.1 if robot.redundant[k].unit == "mm" else 0.01
        assert abs(reached[k] - goal[k]) < tol, (name_, reached[k], goal[k])


@pytest.mark.parametrize("name", [n for n in ROBOTS if n != "smartpal5"])
def test_implementations_in_lockstep(name: str) -> None:
    robot = _robot(name)
    cores = [rd.RedundancySolutionCore(DT, robot=robot, implementation=i) for i in
             ("compiled", "reference")]  # fmt: skip
    q = robot.home_port()
    start = np.asarray(
        rd.RedundancySolutionCore(DT, robot=robot).execute(q, IDENTITY24).xyzR_out, dtype=float
    )
    goal = start.copy()
    goal[:3] += (150.0, -200.0, 50.0)
    for _ in range(150):
        a, b = (c.execute(q, goal) for c in cores)
        assert a.q_ref_out is not None and b.q_ref_out is not None
        np.testing.assert_allclose(a.q_ref_out, b.q_ref_out, atol=1e-9)
        q = np.asarray(a.q_ref_out)


# ------------------------------------------------------------------ named service forms
def test_named_redundancy_selection() -> None:
    core = rd.RedundancySolutionCore(DT, robot=_robot("tiago_dual"))
    assert core.select_redundancy({"torso_lift": True, "right_elbow": True}).ok
    assert core.selection == {
        "base_x": False, "base_y": False, "base_theta": False, "torso_lift": True,
        "right_elbow": True, "left_elbow": False,
    }  # fmt: skip
    free = core.plan.free
    assert free[core.robot.active_index("torso_lift")]
    assert not free[core.robot.active_index("base_x")]
    before = core.selection
    for bad in ({"waist_ry": True}, {"torso_lift": 1}, rd.RedundantAxesMask(), ["torso_lift"]):
        reply = core.select_redundancy(bad)  # type: ignore[arg-type]
        assert reply.id == rd.ReturnCode.BAD_ARGUMENT, reply
        assert core.selection == before


def test_named_limits_keep_the_axes_left_out() -> None:
    core = rd.RedundancySolutionCore(DT, robot=_robot("pr2"))
    defaults = core.default_limits_by_axis()
    assert defaults["torso_lift"] == rd.LimitValue(upper=310.0, lower=0.0)
    assert core.set_redundant_axes_limit({"torso_lift": (50.0, 200.0)}).ok
    limits = core.limits_by_axis
    assert limits["torso_lift"] == rd.LimitValue(upper=200.0, lower=50.0)
    assert {k: v for k, v in limits.items() if k != "torso_lift"} == {
        k: v for k, v in defaults.items() if k != "torso_lift"
    }
    k = core.robot.active_index("torso_lift")
    assert core.plan.lower[k] == pytest.approx(0.05) and core.plan.upper[k] == pytest.approx(0.2)
    for bad, code in (
        ({"torso_lift": (200.0, 50.0)}, rd.ReturnCode.LOWER_ABOVE_UPPER),
        ({"torso_lift": (0.0, math.inf)}, rd.ReturnCode.NOT_FINITE),
        ({"lumbar_ry": (0.0, 1.0)}, rd.ReturnCode.BAD_ARGUMENT),
        ({"torso_lift": "wide"}, rd.ReturnCode.BAD_ARGUMENT),
    ):
        assert core.set_redundant_axes_limit(bad).id == code  # type: ignore[arg-type]
        assert core.limits_by_axis == limits


def test_a_named_limit_holds_in_closed_loop() -> None:
    robot = _robot("tiago_pro")
    core = rd.RedundancySolutionCore(DT, robot=robot)
    loop, start = _start(core)
    lift = robot.index("torso_lift")
    low, high = loop.q[lift] - 10.0, loop.q[lift] + 10.0
    assert core.set_redundant_axes_limit({"torso_lift": (low, high)}).ok
    goal = start.copy()
    goal[2] += 150.0  # both hands up: the lift would like to rise more than 10 mm
    goal[14] += 150.0
    for _ in range(300):
        loop.step(goal)
        assert low - 1e-9 <= loop.q[lift] <= high + 1e-9
    assert loop.q[lift] == pytest.approx(high, abs=0.5)


def test_smartpal5_takes_both_forms_alike() -> None:
    a = rd.RedundancySolutionCore(DT)
    b = rd.RedundancySolutionCore(DT)
    mask = rd.RedundantAxesMask(vehicle_x=False, lumbar_ry=False, left_elbow=False)
    assert a.select_redundancy(mask).ok
    assert b.select_redundancy({k: v for k, v in mask.by_axis().items() if v}).ok
    assert a.selection == b.selection and b.redundancy == mask
    limit = replace_limit(a.default_limits(), lumbar_ry=rd.LimitValue(upper=30.0, lower=-0.3))
    assert a.set_redundant_axes_limit(limit).ok
    assert b.set_redundant_axes_limit({"waist_ry": (-0.3, 30.0)}).ok
    assert a.limits == b.limits and a.limits_by_axis == b.limits_by_axis
    np.testing.assert_array_equal(a.plan.lower, b.plan.lower)


def replace_limit(limit: rd.RedundantLimit, **changes: rd.LimitValue) -> rd.RedundantLimit:
    from dataclasses import replace

    return replace(limit, **changes)


def test_a_fixed_base_has_no_base_axes_and_keeps_its_frame() -> None:
    robot = _robot("synthetic")
    core = rd.RedundancySolutionCore(DT, robot=robot)
    assert robot.redundant_names == ("lift", "yaw", "pitch", "right_elbow", "left_elbow")
    assert core.execute(robot.home_port(), IDENTITY24).error is None  # a valid q_cur_in first
    reply = core.reset_original_frame()
    assert reply.ok and "fixed base" in reply.comment
    assert (core.original_frame.x, core.original_frame.y, core.original_frame.theta) == (0, 0, 0)
