"""The hard guarantees of issue 3 on every shipped robot and the synthetic fixed-base one: random
configurations, modes, types and named masks (no limit or velocity violation, no NaN, unselected
and uncontrolled axes bit-identical, a differential base never steps sideways — all checked every
cycle by :class:`~tests.core.loop.ClosedLoop`), function 5 (CP and redundant-axis motion at
once) in closed loop, and bad input refused with the last command kept."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redundancy as rd

from .loop import DT, ClosedLoop, displaced, pose_error
from .test_robots import IDENTITY24, ROBOTS, _robot, _start

RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL
ARMS = ("right", "left")


@pytest.mark.parametrize("name", ROBOTS)
@settings(max_examples=12, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    mode=st.sampled_from([0, 1, 2]),
    type_=st.sampled_from([RIGHT, LEFT, DUAL]),
    hold=st.booleans(),
    mask_bits=st.integers(0, 2**8 - 1),
)
def test_hard_guarantees_random(
    name: str, seed: int, mode: int, type_: rd.RightLeft, hold: bool, mask_bits: int
) -> None:
    """Random configurations anywhere in the limits (singular ones too), far targets for both
    hands and the redundant axes: every cycle within limits and velocity caps, finite, and the
    axes the mode may not move bit-identical."""
    robot = _robot(name)
    rng = np.random.default_rng(seed)
    core = rd.RedundancySolutionCore(period=DT, robot=robot)
    names = robot.redundant_names
    mask = {n: bool(mask_bits >> i & 1) for i, n in enumerate(names)}
    assert core.select_mode(mode, type_, hold).ok
    assert core.select_redundancy(mask).ok
    lower, upper, _ = robot.active_limits
    a = np.array(robot.active)
    q = robot.home_port()
    q[a] = rng.uniform(
        np.maximum(lower, -3.0) / robot.to_si[a], np.minimum(upper, 3.0) / robot.to_si[a]
    )
    loop = ClosedLoop(core, q)
    arms = [0, 1] if type_ == DUAL else [int(type_)]
    others = [x for x in (0, 1) if x not in arms]
    frozen: list[int] = []
    if mode != 0 or not hold or type_ == DUAL:  # the other arm is held only in mode 0 HOLD
        frozen += [s for o in others for s in robot.arm_slots(ARMS[o])]
    if mode == 0:
        frozen += [robot.index(n) for n in robot.redundant_coordinates if not mask[n]]
    loop.freeze(frozen)
    first = loop.step(IDENTITY24)
    assert first.xyzR_out is not None and first.redun_cur_out is not None
    goal = np.asarray(first.xyzR_out).copy()
    for arm in (0, 1):
        goal[12 * arm : 12 * arm + 12] = displaced(
            goal[12 * arm : 12 * arm + 12], rng.uniform(-600, 600, 3), rng.uniform(-90, 90, 3)
        )
    redun = np.asarray(first.redun_cur_out) + rng.uniform(-60, 60, len(names))
    for _ in range(40):
        loop.step(goal, redun)


@pytest.mark.parametrize("name", ROBOTS)
def test_an_unselected_axis_stays_bit_identical_and_a_selected_one_moves(name: str) -> None:
    robot = _robot(name)
    core = rd.RedundancySolutionCore(DT, robot=robot)
    loop, start = _start(core)
    coordinates = robot.redundant_coordinates
    kept, used = coordinates[-1], list(coordinates[:-1])
    assert core.select_redundancy({n: True for n in used}).ok
    loop.freeze([robot.index(kept)])  # checked every cycle
    goal = start.copy()
    goal[:12] = displaced(start[:12], np.array([250.0, -100.0, 80.0]), np.zeros(3))
    goal[12:] = displaced(start[12:], np.array([250.0, 100.0, 80.0]), np.zeros(3))
    home = loop.q.copy()
    for _ in range(150):
        loop.step(goal)
    moved = {n: abs(loop.q[robot.index(n)] - home[robot.index(n)]) for n in used}
    assert max(moved.values()) > 1.0, moved


@pytest.mark.parametrize("arm", [0, 1])
@pytest.mark.parametrize("name", ROBOTS)
def test_the_uncontrolled_arm_stays_bit_identical(name: str, arm: int) -> None:
    robot = _robot(name)
    core = rd.RedundancySolutionCore(DT, robot=robot)
    loop, start = _start(core)
    assert core.select_mode(rd.Mode.CP, (RIGHT, LEFT)[arm], False).ok
    loop.freeze(list(robot.arm_slots(ARMS[1 - arm])))
    goal = start.copy()
    s = slice(12 * arm, 12 * arm + 12)
    goal[s] = displaced(start[s], np.array([60.0, 40.0 - 80.0 * arm, 50.0]), np.array([5.0, 0, 0]))
    for _ in range(600):  # PR2's left arm, the slowest, needs ≈ 450 cycles
        loop.step(goal)
    mm, deg = pose_error(loop.hand(arm), goal[s])
    assert mm < 0.1 and deg < 0.01, (mm, deg)


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
@pytest.mark.parametrize("name", ROBOTS)
def test_cp_and_redundant_axis_motion_together(name: str, implementation: str) -> None:
    """Function 5 (mode 2, DUAL): both hands to new poses while a torso axis and an elbow angle
    follow their own targets; all meet issue 3's numbers."""
    robot = _robot(name)
    core = rd.RedundancySolutionCore(DT, robot=robot, implementation=implementation)
    loop, start = _start(core)
    assert core.select_mode(rd.Mode.CP_AND_REDUNDANT, DUAL, False).ok
    first = core.execute(loop.q, start)
    assert first.redun_cur_out is not None
    redun = np.asarray(first.redun_cur_out, dtype=float).copy()
    torso = next(c for c in robot.redundant_coordinates if c not in robot.base_names)
    k_torso = robot.redundant_index(torso)
    redun[k_torso] += 20.0 if robot.redundant[k_torso].unit == "mm" else 2.0
    if robot.base_kind != "fixed":
        redun[robot.redundant_index(robot.base_names[0])] += 50.0  # straight ahead
    goal = start.copy()
    goal[:12] = displaced(start[:12], np.array([60.0, -30.0, 40.0]), np.zeros(3))
    goal[12:] = displaced(start[12:], np.array([60.0, 30.0, 40.0]), np.zeros(3))
    for _ in range(500):
        loop.step(goal, redun)
    for a in (0, 1):
        mm, deg = pose_error(loop.hand(a), goal[12 * a : 12 * a + 12])
        assert mm < 0.1 and deg < 0.01, (a, mm, deg)
    reached = loop.record.redun[-1]
    for k in [k_torso] + ([robot.redundant_index(robot.base_names[0])] if robot.base_names else []):
        tol = 0.1 if robot.redundant[k].unit == "mm" else 0.01
        assert abs(reached[k] - redun[k]) < tol, (robot.redundant_names[k], reached[k], redun[k])


@pytest.mark.parametrize("name", ROBOTS)
def test_bad_input_is_refused_and_the_last_command_kept(name: str) -> None:
    robot = _robot(name)
    core = rd.RedundancySolutionCore(DT, robot=robot)
    q = robot.home_port()
    redun = np.zeros(robot.n_redundant)
    good = core.execute(q, IDENTITY24, redun)
    assert good.error is None and good.q_ref_out is not None
    bad_inputs = {
        "q_cur_in": [q[:-1], np.r_[q[:-1], math.nan], np.r_[q, 0.0]],
        "xyzR_in": [np.r_[IDENTITY24[:-1]], np.r_[IDENTITY24[:5], 1.01, IDENTITY24[6:]]],
        "redun_ref_in": [redun[:-1], np.r_[redun[:-1], math.inf]],
    }
    for port, values in bad_inputs.items():
        for value in values:
            args = {"q_cur_in": q, "xyzR_in": IDENTITY24, "redun_ref_in": redun, port: value}
            out = core.execute(args["q_cur_in"], args["xyzR_in"], args["redun_ref_in"])
            assert out.error is not None and port in out.error and out.status_out[0] == 0.0
            assert out.q_ref_out is not None
            np.testing.assert_array_equal(out.q_ref_out, good.q_ref_out)
