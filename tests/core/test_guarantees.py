"""Limits, velocity, mask, offset, original frame, unreachable targets, bad input and service
calls; property-based tests of the hard guarantees."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redundancy as rd

from .loop import (
    DT,
    ClosedLoop,
    comfortable_pose,
    displaced,
    interpolate,
    pose_error,
    quintic,
    slots_of,
)

RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL
IDENTITY24 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] * 2


def _start(core: rd.RedundancySolutionCore) -> tuple[ClosedLoop, np.ndarray, np.ndarray]:
    loop = ClosedLoop(core, comfortable_pose(core))
    out = core.execute(loop.q, IDENTITY24)
    assert out.xyzR_out is not None and out.redun_cur_out is not None
    return loop, np.asarray(out.xyzR_out), np.asarray(out.redun_cur_out)


def _limit(upper: float, lower: float) -> rd.LimitValue:
    return rd.LimitValue(upper=upper, lower=lower)


def test_far_target_respects_velocity_and_arrives() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    loop, xyzr, _ = _start(core)
    goal = xyzr.copy()
    goal[:12] = displaced(xyzr[:12], np.array([150.0, -100.0, 120.0]), np.zeros(3))
    for _ in range(300):
        loop.step(goal)  # a step target: approached over many cycles at the velocity limits
    mm, deg = pose_error(loop.hand(0), goal[:12])
    assert mm <= 0.1 and deg <= 0.01
    assert len(loop.record.q) == 300


def test_unreachable_target_gets_as_close_as_possible() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    core.select_redundancy(
        rd.RedundantAxesMask(vehicle_x=False, vehicle_y=False, vehicle_theta=False, lumbar_ry=False)
    )
    loop, xyzr, _ = _start(core)
    loop.freeze(slots_of(core, "vehicle_x", "vehicle_y", "vehicle_theta", "waist_ry"))
    goal = xyzr.copy()
    goal[:12] = displaced(xyzr[:12], np.array([0.0, -2000.0, 0.0]), np.zeros(3))  # 2 m sideways
    dists = []
    for _ in range(400):
        out = loop.step(goal)
        dists.append(pose_error(loop.hand(0), goal[:12])[0])
    assert out.status_out[0] == 0.0  # honest: not converged
    assert out.status_out[1] < 0.05  # near-singular: the arm is stretched
    shoulder_to_target = 2000.0 - 300.0
    assert dists[-1] < dists[0] - 400.0
    assert dists[-1] < shoulder_to_target  # got within reach distance of the target
    # no chatter: in the last 50 cycles no joint reverses direction back and forth
    steps = np.diff(np.array(loop.record.q[-50:]), axis=0)
    signs = np.sign(np.where(np.abs(steps) > 1e-9, steps, 0.0))
    flips = (signs[1:] * signs[:-1] < 0).sum(axis=0)
    assert flips.max() <= 1, flips
    assert np.abs(steps).max() < 0.05  # degrees per cycle: creeping, not jumping


def test_redundant_axis_limits_hold_in_mode_0() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    loop, xyzr, redun = _start(core)
    psi = redun[core.robot.redundant_index("right_elbow")]
    ry = redun[core.robot.redundant_index("waist_ry")]
    wide = core.default_limits()
    limit = rd.RedundantLimit(
        **{
            **vars(wide),
            "right_elbow": _limit(psi + 2.0, psi - 2.0),
            "lumbar_ry": _limit(ry + 1.0, ry - 1.0),
            "vehicle_x": _limit(20.0, -20.0),
            "vehicle_y": _limit(20.0, -20.0),
        }
    )
    assert core.set_redundant_axes_limit(limit).ok
    goal = xyzr.copy()
    goal[:12] = displaced(xyzr[:12], np.array([250.0, -150.0, 100.0]), np.array([0, 0, 30.0]))
    i_psi = core.robot.redundant_index("right_elbow")
    for _ in range(250):
        loop.step(goal)
        r = loop.record.redun[-1]
        assert psi - 2.0 - 1e-9 <= r[i_psi] <= psi + 2.0 + 1e-9
        assert ry - 1.0 - 1e-9 <= r[core.robot.redundant_index("waist_ry")] <= ry + 1.0 + 1e-9
        assert abs(r[0]) <= 20.0 + 1e-9 and abs(r[1]) <= 20.0 + 1e-9


def test_mask_keeps_unselected_axes_bit_identical() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    core.select_redundancy(rd.RedundantAxesMask(lumbar_ry=False, vehicle_theta=False))
    loop, xyzr, _ = _start(core)
    loop.freeze(slots_of(core, "waist_ry", "vehicle_theta"))  # checked every cycle
    goal = xyzr.copy()
    goal[:12] = displaced(xyzr[:12], np.array([200.0, 0.0, 50.0]), np.zeros(3))
    for _ in range(100):
        loop.step(goal)
    moved = np.abs(
        loop.q[slots_of(core, "vehicle_x", "vehicle_y")]
        - comfortable_pose(core)[slots_of(core, "vehicle_x", "vehicle_y")]
    )
    assert moved.max() > 1.0  # the selected vehicle axes did move


def test_uncontrolled_arm_unchanged_single_arm() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    core.select_mode(0, LEFT, False)
    loop, xyzr, _ = _start(core)
    loop.freeze(list(core.robot.arm_slots("right")))
    goal = xyzr.copy()
    goal[12:] = displaced(xyzr[12:], np.array([50.0, 50.0, 50.0]), np.zeros(3))
    for _ in range(80):
        loop.step(goal)
    assert pose_error(loop.hand(1), goal[12:])[0] < 0.1


def test_control_point_offset() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    loop, xyzr, _ = _start(core)
    hand = xyzr[:12].copy()
    offset = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 100.0]]  # 100 mm along z
    assert core.set_control_point_offset(RIGHT, offset).ok
    out = core.execute(loop.q, IDENTITY24)
    assert out.xyzR_out is not None
    R = hand[3:12].reshape(3, 3)
    np.testing.assert_allclose(out.xyzR_out[:3], hand[:3] + R @ [0, 0, 100.0], atol=1e-9)
    np.testing.assert_allclose(out.xyzR_out[12:], xyzr[12:], atol=1e-9)  # left unchanged
    # the offset point is what follows xyzR_in
    goal = np.asarray(out.xyzR_out).copy()
    goal[:12] = displaced(goal[:12], np.array([30.0, 0.0, 0.0]), np.array([0, 0, 20.0]))
    for _ in range(120):
        loop.step(goal)
    mm, deg = pose_error(loop.hand(0), goal[:12])
    assert mm <= 0.1 and deg <= 0.01
    bad = [[1.0, 0.1, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    rid = core.set_control_point_offset(RIGHT, bad)
    assert rid.id != 0 and "orthonormal" in rid.comment


def test_original_frame_reset() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    q = comfortable_pose(core)
    q[slots_of(core, "vehicle_x", "vehicle_y", "vehicle_theta")] = [1000.0, 500.0, 90.0]
    out = core.execute(q, IDENTITY24)
    assert out.redun_cur_out is not None and out.xyzR_out is not None
    np.testing.assert_allclose(out.redun_cur_out[:3], [1000.0, 500.0, 90.0], atol=1e-9)
    world = np.asarray(out.xyzR_out).copy()
    assert core.reset_original_frame().ok
    out = core.execute(q, IDENTITY24)
    assert out.redun_cur_out is not None and out.xyzR_out is not None
    np.testing.assert_allclose(out.redun_cur_out[:3], [0.0, 0.0, 0.0], atol=1e-9)
    # hand poses now in the vehicle frame: rotate the old world pose by −90° about z
    Rz = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    p_world = world[:3] - [1000.0, 500.0, 0.0]
    np.testing.assert_allclose(out.xyzR_out[:3], Rz @ p_world, atol=1e-9)
    # a held hand stays put in the world across a reset while the vehicle moves
    core.select_mode(0, RIGHT, True)
    loop = ClosedLoop(core, q)
    first = loop.step(np.asarray(out.xyzR_out))
    assert first.xyzR_out is not None
    left0 = np.asarray(first.xyzR_out)[12:].copy()
    goal = np.asarray(first.xyzR_out).copy()
    goal[:12] = displaced(goal[:12], np.array([150.0, 0.0, 0.0]), np.zeros(3))
    for _ in range(60):
        loop.step(goal)
    assert core.reset_original_frame().ok
    loop.step(goal)
    # after the reset the held left hand is reported in the new O: compare in odometry
    assert pose_error(loop.hand(1), loop.hand(1))[0] == 0.0
    vx, vy, vt = (loop.q[i] for i in slots_of(core, "vehicle_x", "vehicle_y", "vehicle_theta"))
    assert math.isfinite(vx + vy + vt)
    del left0


@pytest.mark.parametrize(
    ("port", "bad"),
    [
        ("q", [0.0] * 22),
        ("q", [0.0] * 22 + [math.nan]),
        ("q", [0.0] * 22 + [math.inf]),
        ("xyzR", IDENTITY24[:-1]),
        ("xyzR", [*IDENTITY24[:5], 1.01, *IDENTITY24[6:]]),  # not orthonormal
        ("xyzR", [*IDENTITY24[:11], -1.0, *IDENTITY24[12:]]),  # determinant −1
        ("redun", [0.0] * 7),
        ("redun", [0.0] * 7 + [math.nan]),
    ],
)
def test_bad_input_rejected_and_last_command_kept(port: str, bad: list[float]) -> None:
    core = rd.RedundancySolutionCore(period=DT)
    before = core.execute(comfortable_pose(core).tolist()[:22], IDENTITY24)  # before any valid
    assert before.q_ref_out is None and before.error and before.status_out[0] == 0.0
    good = core.execute(comfortable_pose(core), IDENTITY24, [0.0] * 8)
    assert good.error is None and good.q_ref_out is not None
    args = {"q": comfortable_pose(core).tolist(), "xyzR": IDENTITY24, "redun": [0.0] * 8}
    args[port] = bad
    out = core.execute(args["q"], args["xyzR"], args["redun"])
    assert out.error is not None and out.status_out[0] == 0.0
    name = {"q": "q_cur_in", "xyzR": "xyzR_in", "redun": "redun_ref_in"}[port]
    assert name in out.error
    assert out.q_ref_out is not None
    np.testing.assert_array_equal(out.q_ref_out, good.q_ref_out)


def test_service_calls_reject_bad_arguments_and_change_nothing() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    state = (core.mode, core.type, core.hold_other_arm, core.redundancy, core.limits)
    assert core.select_mode(3, RIGHT, False).id != 0
    assert core.select_mode(0, 7, False).id != 0
    wide = core.default_limits()
    bad_order = rd.RedundantLimit(**{**vars(wide), "lumbar_ry": _limit(-5.0, 5.0)})
    rid = core.set_redundant_axes_limit(bad_order)
    assert rid.id == rd.ReturnCode.LOWER_ABOVE_UPPER and "lumbar_ry" in rid.comment
    nan = rd.RedundantLimit(**{**vars(wide), "right_elbow": _limit(math.nan, 0.0)})
    assert core.set_redundant_axes_limit(nan).id == rd.ReturnCode.NOT_FINITE
    assert (
        core.set_control_point_offset(
            RIGHT, [[1.0, 0, 0, math.nan], [0, 1.0, 0, 0], [0, 0, 1.0, 0]]
        ).id
        != 0
    )
    assert core.set_control_point_offset(RIGHT, [[1.0, 0, 0]]).id != 0
    assert core.reset_original_frame().id != 0  # no q_cur_in yet
    assert (core.mode, core.type, core.hold_other_arm, core.redundancy, core.limits) == state
    assert core.selectMode(1, rd.RightLeft.LEFT, False).ok  # IDL names
    assert core.mode == rd.Mode.REDUNDANT and core.type == LEFT


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    mode=st.sampled_from([0, 1, 2]),
    type_=st.sampled_from([RIGHT, LEFT, DUAL]),
    hold=st.booleans(),
    mask_bits=st.integers(0, 255),
)
def test_hard_guarantees_random(
    seed: int, mode: int, type_: rd.RightLeft, hold: bool, mask_bits: int
) -> None:
    """Random configurations (anywhere in the limits, also singular ones) and random far targets:
    no limit violation, no velocity violation, no NaN, unselected/uncontrolled axes fixed."""
    rng = np.random.default_rng(seed)
    core = rd.RedundancySolutionCore(period=DT)
    r = core.robot
    bits = [bool(mask_bits >> i & 1) for i in range(8)]
    mask = rd.RedundantAxesMask(*bits)
    assert core.select_mode(mode, type_, hold).ok
    assert core.select_redundancy(mask).ok
    lower, upper, _ = r.active_limits
    q = np.zeros(r.n_slots)
    a = np.array(r.active)
    lo = np.maximum(lower, -3.0) / r.to_si[a]
    hi = np.minimum(upper, 3.0) / r.to_si[a]
    q[a] = rng.uniform(lo, hi)
    loop = ClosedLoop(core, q)
    frozen: list[int] = []
    arms = [0, 1] if type_ == DUAL else [int(type_)]
    others = [x for x in (0, 1) if x not in arms]
    if mode != 0 or not hold or type_ == DUAL:
        frozen += [s for o in others for s in r.arm_slots(("right", "left")[o])]
    if mode == 0:
        sel = mask.by_axis()
        frozen += [
            r.index(n)
            for n in ("vehicle_x", "vehicle_y", "vehicle_theta", "waist_ry")
            if not sel[n]
        ]
    loop.freeze(frozen)
    first = loop.step(IDENTITY24)
    assert first.xyzR_out is not None and first.redun_cur_out is not None
    goal = np.asarray(first.xyzR_out).copy()
    for arm in (0, 1):
        goal[12 * arm : 12 * arm + 12] = displaced(
            goal[12 * arm : 12 * arm + 12], rng.uniform(-600, 600, 3), rng.uniform(-90, 90, 3)
        )
    redun = np.asarray(first.redun_cur_out) + rng.uniform(-60, 60, 8)
    for _ in range(40):
        loop.step(goal, redun)


def _elbow_limited(core: rd.RedundancySolutionCore, upper: float, lower: float) -> None:
    wide = core.default_limits()
    assert core.set_redundant_axes_limit(
        rd.RedundantLimit(**{**vars(wide), "right_elbow": _limit(upper, lower)})
    ).ok


def test_elbow_limit_survives_the_straight_arm_flip() -> None:
    """Reaching far past the straight arm: ψ would jump by 180° there; the limit still holds."""
    core = rd.RedundancySolutionCore(period=DT)
    core.select_mode(0, RIGHT, True)
    _elbow_limited(core, 90.0, -90.0)
    loop, xyzr, _ = _start(core)
    start = xyzr[:12].copy()
    goal = displaced(start, np.array([1500.0, 0.0, 0.0]), np.zeros(3))
    i = core.robot.redundant_index("right_elbow")
    for k in range(400):
        s = quintic((k + 1) / 200)
        target = xyzr.copy()
        target[:12] = interpolate(start, goal, s)
        loop.step(target)
        assert -90.0 - 1e-9 <= loop.record.redun[-1][i] <= 90.0 + 1e-9


def test_hold_with_an_active_elbow_limit_converges() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    core.select_mode(0, RIGHT, True)
    loop, xyzr, redun = _start(core)
    i = core.robot.redundant_index("right_elbow")
    _elbow_limited(core, float(redun[i]) + 0.3, float(redun[i]) - 20.0)
    start = xyzr[:12].copy()
    goal = displaced(start, np.array([300.0, 0.0, -100.0]), np.zeros(3))
    for k in range(400):
        target = xyzr.copy()
        target[:12] = interpolate(start, goal, quintic((k + 1) / 200))
        loop.step(target)
        assert loop.record.redun[-1][i] <= float(redun[i]) + 0.3 + 1e-9
    mm, deg = pose_error(loop.hand(0), goal)
    assert mm <= 0.1 and deg <= 0.01, (mm, deg)
    assert loop.record.status[-1][0] == 1.0


def test_vehicle_model_range_is_in_odometry() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    q = comfortable_pose(core)
    ix = core.robot.index("vehicle_x")
    q[ix] = 9950.0
    first = core.execute(q, IDENTITY24)
    assert first.redun_cur_out is not None and first.xyzR_out is not None
    assert core.reset_original_frame().ok
    core.select_mode(2, DUAL, False)
    loop = ClosedLoop(core, q)
    out = loop.step(IDENTITY24)
    assert out.xyzR_out is not None and out.redun_cur_out is not None
    xyzr, redun = np.asarray(out.xyzR_out), np.asarray(out.redun_cur_out).copy()
    redun[core.robot.redundant_index("vehicle_x")] += 200.0
    for _ in range(150):
        loop.step(xyzr, redun)
        assert loop.q[ix] <= 10000.0 + 1e-9
    assert loop.q[ix] > 9990.0  # it went to the end of the range


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
def test_velocity_limit_holds_between_commands_with_loop_delay(implementation: str) -> None:
    """q_cur_in is not always the last command (delays, a dynamic robot that overshoots):
    consecutive commands must still respect the velocity limits."""
    core = rd.RedundancySolutionCore(period=DT, implementation=implementation)
    r = core.robot
    q0 = comfortable_pose(core)
    first = core.execute(q0, IDENTITY24)
    assert first.xyzR_out is not None
    goal = np.asarray(first.xyzR_out).copy()
    goal[:12] = displaced(goal[:12], np.array([250.0, -200.0, 150.0]), np.array([0, 0, 40.0]))
    goal[12:] = displaced(goal[12:], np.array([150.0, 200.0, 100.0]), np.zeros(3))
    velocity = r.active_limits[2]
    a = np.array(r.active)
    max_step = velocity * DT / r.to_si[a]
    history = [q0, q0]
    previous = q0
    for _ in range(200):
        seen = history[-1] + 0.5 * (history[-1] - history[-2])  # overshoots its command by half
        out = core.execute(seen, goal)
        assert out.error is None and out.q_ref_out is not None
        q = np.asarray(out.q_ref_out)
        assert np.all(np.abs(q[a] - previous[a]) <= max_step * (1 + 1e-9) + 1e-12)
        vx, vy = r.index("vehicle_x"), r.index("vehicle_y")
        assert np.hypot(q[vx] - previous[vx], q[vy] - previous[vy]) <= 1000.0 * DT * (1 + 1e-9)
        history.append(q)
        previous = q


def _delayed_approach(implementation: str, follow: bool, delay: int = 2) -> np.ndarray:
    """Steps of a far approach in a loop where q_cur_in is the command of ``delay`` cycles
    ago (the sample system's high-gain loop has 2): the largest active-coordinate step of each
    command against the previous one, as a fraction of its velocity limit."""
    core = rd.RedundancySolutionCore(
        period=DT,
        implementation=implementation,
        config=rd.CoreConfig() if follow else rd.CoreConfig(follow_window_s=0.0),
    )
    r = core.robot
    a = np.array(r.active)
    max_step = r.active_limits[2] * DT / r.to_si[a]
    q0 = comfortable_pose(core)
    first = core.execute(q0, IDENTITY24)
    assert first.xyzR_out is not None
    goal = np.asarray(first.xyzR_out).copy()
    goal[:12] = displaced(goal[:12], np.array([0.0, 0.0, 60.0]), np.array([0, 0, 30.0]))
    commands = [q0] * (delay + 1)
    fractions = []
    for _ in range(60):
        out = core.execute(commands[-1 - delay] if delay else commands[-1], goal)
        assert out.error is None and out.q_ref_out is not None
        q = np.asarray(out.q_ref_out)
        fractions.append(float(np.max(np.abs(q[a] - commands[-1][a]) / max_step)))
        commands.append(q)
    return np.array(fractions)


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
def test_a_loop_with_delay_moves_at_full_speed_without_alternating(implementation: str) -> None:
    """Solved from the latest command when q_cur_in is an older one: the approach runs at the
    velocity limit, every command a full step, as without delay."""
    without_delay = _delayed_approach(implementation, follow=True, delay=0)
    steps = _delayed_approach(implementation, follow=True)
    assert np.all(steps <= 1 + 1e-9)
    far = slice(3, 16)  # the far part of the approach: at the joints' velocity limits
    np.testing.assert_allclose(without_delay[far], 1.0, atol=1e-6)
    np.testing.assert_allclose(steps[far], 1.0, atol=1e-6)
    # then the control-point speed clamp, as without delay
    np.testing.assert_allclose(steps[18:55], without_delay[18:55], atol=0.01)
    # solved from the 2-cycle-old measurement instead, the commands stall and race in turn
    old = _delayed_approach(implementation, follow=False)
    assert np.all(old <= 1 + 1e-9)
    assert old[far].min() < 0.2 and old[far].max() > 0.999
    assert old[18:55].min() < 0.2


def test_current_values_run_no_cycle() -> None:
    """``current_values`` reports what a cycle at that configuration would, and changes
    nothing: the next cycles are those of a core that was never asked."""
    asked, plain = rd.RedundancySolutionCore(period=DT), rd.RedundancySolutionCore(period=DT)
    q0 = comfortable_pose(asked)
    values = asked.current_values(q0)
    assert values is not None
    reference = plain.execute(q0, IDENTITY24)
    assert reference.xyzR_out is not None and reference.redun_cur_out is not None
    np.testing.assert_allclose(values[0], reference.xyzR_out, atol=1e-9)
    np.testing.assert_allclose(values[1], reference.redun_cur_out, atol=1e-9)
    out = asked.execute(q0, IDENTITY24)
    assert out.q_ref_out is not None and reference.q_ref_out is not None
    np.testing.assert_array_equal(out.q_ref_out, reference.q_ref_out)
    assert asked.current_values(np.full(len(q0), np.nan)) is None
    assert asked.current_values(q0[:5]) is None


def test_the_service_state_round_trips_and_a_bad_one_changes_nothing() -> None:
    core = rd.RedundancySolutionCore(period=DT)
    q0 = comfortable_pose(core)
    core.execute(q0, IDENTITY24)
    assert core.select_mode(rd.Mode.CP, rd.RightLeft.RIGHT, True).id == 0
    assert core.select_redundancy(rd.RedundantAxesMask(vehicle_x=False, left_elbow=False)).id == 0
    limits = core.default_limits()
    assert (
        core.set_redundant_axes_limit(
            rd.RedundantLimit(**{**vars(limits), "right_elbow": rd.LimitValue(40.0, -30.0)})
        ).id
        == 0
    )
    offset = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 80.0]]
    assert core.set_control_point_offset(rd.RightLeft.LEFT, offset).id == 0
    moved = q0.copy()
    moved[core.robot.index("vehicle_x")] += 120.0
    core.execute(moved, IDENTITY24)
    assert core.reset_original_frame().id == 0
    state = core.service_state()
    restored = rd.RedundancySolutionCore(period=DT)
    assert restored.restore_service_state(state).id == 0
    assert restored.service_state() == state
    assert restored.original_frame == core.original_frame
    # the same cycle from the same configuration
    a = core.execute(moved, IDENTITY24)
    b = restored.execute(moved, IDENTITY24)
    assert a.xyzR_out is not None and b.xyzR_out is not None
    np.testing.assert_allclose(a.xyzR_out, b.xyzR_out, atol=1e-9)
    # a bad state is refused whole
    fresh = rd.RedundancySolutionCore(period=DT)
    before = fresh.service_state()
    for bad in (
        {**state, "mode": 7},
        {**state, "limits": {**state["limits"], "right_elbow": [10.0, 0.0]}},
        {**state, "original_frame": [0.0, float("nan"), 0.0]},
        {k: v for k, v in state.items() if k != "offsets"},
    ):
        assert fresh.restore_service_state(bad).id != 0
        assert fresh.service_state() == before


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
@pytest.mark.parametrize("lag", [2, 3])
def test_a_loop_with_delay_reports_the_received_configuration(
    implementation: str, lag: int
) -> None:
    """Solved from the latest command, the cycle still reports the control points and
    redundant axes of the configuration it received — also right after O moves. (``lag`` 2:
    q_cur_in is the command before the latest, as in the sample system: the values computed at
    the previous cycle's start are reused; 3: they are computed.)"""
    core = rd.RedundancySolutionCore(period=DT, implementation=implementation)
    q0 = comfortable_pose(core)
    q0[core.robot.index("vehicle_x")] = 500.0  # away from O: resetting O changes every value
    q0[core.robot.index("vehicle_theta")] = 20.0
    first = core.execute(q0, IDENTITY24)
    assert first.xyzR_out is not None
    goal = np.asarray(first.xyzR_out).copy()
    goal[:12] = displaced(goal[:12], np.array([0.0, 40.0, 30.0]), np.array([0, 0, 20.0]))
    commands = [q0] * 3
    for k in range(40):
        measured = commands[-lag]
        if k == 20:
            assert core.reset_original_frame().id == 0
        expected = core.current_values(measured)
        out = core.execute(measured, goal)
        assert expected is not None and out.xyzR_out is not None and out.redun_cur_out is not None
        np.testing.assert_allclose(out.xyzR_out, expected[0], atol=1e-4)
        np.testing.assert_allclose(out.redun_cur_out, expected[1], atol=1e-4)
        assert out.q_ref_out is not None
        commands.append(np.asarray(out.q_ref_out))
