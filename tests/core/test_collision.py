"""Self-collision avoidance in closed loop (issue 10): hands, elbows and the body driven into
each other in every mode that can produce it, on more than one robot.

Each motion is run twice: with ``collision_avoidance`` (the default) every cycle's smallest
distance stays ≥ d_safe − 1 mm, and the same run without it does collide (its smallest
distance goes below that), so each test can fail. The hard guarantees of the harness (joint
and velocity limits, frozen slots, a differential base's no-sideways rule) hold every cycle.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pytest

import redundancy as rd
from redundancy.model import RobotDescription, load_robot

from .loop import DT, ClosedLoop, pose_error, quintic

RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL
IDENTITY24 = np.tile(np.r_[0.0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], 2)
SAFE_MM = 20.0  # CoreConfig().collision_safe_distance
MARGIN_MM = 1.0


@functools.cache
def _robot(name: str) -> RobotDescription:
    return load_robot(name)


@dataclass
class Run:
    """What a closed-loop run recorded (port units)."""

    min_mm: list[float] = field(default_factory=list)
    pairs: list[tuple[str, str] | None] = field(default_factory=list)
    limited: list[bool] = field(default_factory=list)
    xyzr: list[np.ndarray] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    status: list[np.ndarray] = field(default_factory=list)

    @property
    def smallest(self) -> float:
        return min(self.min_mm)


# a motion: (core after its first cycle, start xyzR, start redun) → per-cycle (xyzR, redun)
Targets = Callable[
    [rd.RedundancySolutionCore, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray | None]
]


def _shape_centre(core: rd.RedundancySolutionCore, link: str) -> np.ndarray:
    """The centre [mm, in O] of the first collision shape on ``link`` (after a cycle)."""
    geometry = core.robot.collision
    index = next(i for i, s in enumerate(geometry.shapes) if s.link == link)
    return np.asarray(core.collision.world[index][:3, 3]) * 1e3


def run(
    robot: str,
    mode: int,
    type_: rd.RightLeft,
    hold: bool,
    targets: Targets,
    avoid: bool,
    cycles: int = 500,
    ramp: int = 250,
    selection: dict[str, bool] | None = None,
    implementation: str = "compiled",
) -> Run:
    """The closed loop from ``robot``'s home: the targets of ``targets`` (final xyzR, redun),
    approached along a quintic over ``ramp`` cycles, then held."""
    config = rd.CoreConfig(collision_avoidance=avoid)
    core = rd.RedundancySolutionCore(
        DT, robot=_robot(robot), config=config, implementation=implementation
    )
    loop = ClosedLoop(core, core.robot.home_port())
    probe = rd.RedundancySolutionCore(DT, robot=core.robot, config=config)
    first = probe.execute(loop.q, IDENTITY24)
    start_x = np.asarray(first.xyzR_out, dtype=float)
    start_r = np.asarray(first.redun_cur_out, dtype=float)
    goal_x, goal_r = targets(probe, start_x, start_r)
    assert core.select_mode(mode, type_, hold).ok
    if selection is not None:
        assert core.select_redundancy(selection).ok
    record = Run()
    for k in range(cycles):
        s = quintic((k + 1) / ramp)
        x = start_x + s * (goal_x - start_x)  # positions; rotations kept (goal keeps them)
        r = None if goal_r is None else start_r + s * (goal_r - start_r)
        out = loop.step(x, r)
        record.min_mm.append(out.min_distance_mm)
        record.pairs.append(out.closest_pair)
        record.limited.append(out.collision_limited)
        record.xyzr.append(np.asarray(out.xyzR_out))
        record.q.append(loop.q.copy())
        record.status.append(np.asarray(out.status_out))
    return record


def _check_pair(
    robot: str, mode: int, type_: rd.RightLeft, hold: bool, targets: Targets, **kw: object
) -> tuple[Run, Run]:
    on = run(robot, mode, type_, hold, targets, True, **kw)  # type: ignore[arg-type]
    off = run(robot, mode, type_, hold, targets, False, **kw)  # type: ignore[arg-type]
    assert on.smallest >= SAFE_MM - MARGIN_MM, (on.smallest, on.pairs[int(np.argmin(on.min_mm))])
    assert off.smallest < SAFE_MM - MARGIN_MM, (
        "the motion does not collide without avoidance",
        off.smallest,
    )
    assert any(on.limited), "the constraint never bound the step"
    return on, off


def _no_chatter(record: Run, robot: str) -> None:
    """No chatter: the smallest distance approaches d_safe without oscillating (its rate
    changes sign at most a few times — a constraint switching on and off every other cycle
    would flip it each cycle), and no cycle's step of a coordinate reverses at full speed."""
    d = np.diff(np.array(record.min_mm))
    signs = np.sign(d[np.abs(d) > 1e-3])
    flips = int(np.count_nonzero(np.diff(signs)))
    assert flips <= 8, flips
    r = _robot(robot)
    _, _, velocity = r.active_limits
    step = velocity * DT / r.to_si[np.array(r.active)]
    dq = np.diff(np.array(record.q)[:, np.array(r.active)], axis=0) / step
    reversal = np.minimum(np.abs(dq[1:]), np.abs(dq[:-1])) * (np.sign(dq[1:]) != np.sign(dq[:-1]))
    assert reversal.max() <= 0.5, reversal.max()


# ----------------------------------------------------------------------------- the motions
def both_hands_to_one_point(
    core: rd.RedundancySolutionCore, x: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, None]:
    goal = x.copy()
    mid = 0.5 * (x[0:3] + x[12:15])
    goal[0:3] = mid
    goal[12:15] = mid
    return goal, None


def right_hand_through_trunk(
    core: rd.RedundancySolutionCore, x: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, None]:
    goal = x.copy()
    goal[0:3] = _shape_centre(core, core.robot.trunk_frame)
    return goal, None


def right_hand_into_vehicle(
    core: rd.RedundancySolutionCore, x: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, None]:
    goal = x.copy()
    centre = _shape_centre(core, "base_link")
    goal[0:3] = (x[0] + 0.3 * (centre[0] - x[0]), x[1], centre[2])
    return goal, None


def right_hand_to_left_shoulder(
    core: rd.RedundancySolutionCore, x: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, None]:
    goal = x.copy()
    goal[0:3] = _left_shoulder(core)
    return goal, None


def _left_shoulder(core: rd.RedundancySolutionCore) -> np.ndarray:
    """The centre [mm, O] of the left arm's first shape (on the shoulder)."""
    links = {s.link for s in core.robot.collision.shapes}
    chain_links = [lk for lk in core.robot.collision.links if lk in links]
    shoulder = core.robot.arms["left"].joints[0]
    first = next(
        lk
        for lk in chain_links
        if shoulder in core.kinematics.model.names
        and core.kinematics.model.frames[core.kinematics.model.getFrameId(lk)].parentJoint
        == core.kinematics.model.getJointId(shoulder)
    )
    return _shape_centre(core, first)


def right_elbow_inward(
    core: rd.RedundancySolutionCore, x: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    goal = r.copy()
    goal[core.robot.redundant_index("right_elbow")] += 70.0  # + is inward for the right arm
    return x.copy(), goal


# ------------------------------------------------------------------------------- the tests
@pytest.mark.parametrize("robot", ["smartpal5", "tiago_dual"])
def test_both_hands_sent_to_one_point(robot: str) -> None:
    on, _ = _check_pair(robot, 0, DUAL, False, both_hands_to_one_point)
    _no_chatter(on, robot)


ARM_ONLY = {"right_elbow": True}  # mode 0 with the body locked: the arm alone


@pytest.mark.parametrize(
    ("robot", "mode", "hold", "selection", "smooth"),
    [
        # SmartPal5's arm alone: one cycle where J4 reaches its upper limit while J6 sits
        # locked at its lower one reverses right_j3 at 0.86 × its velocity limit (joint
        # limits, not the collision rows: docs/algorithms.md §14, caveats)
        ("smartpal5", 0, False, ARM_ONLY, False),  # [2] CP, the arm alone
        ("smartpal5", 0, True, ARM_ONLY, False),  # [3] HOLD of the other arm, the body locked
        ("smartpal5", 2, False, None, True),  # [5] CP + redundant axes
        ("pr2", 0, True, ARM_ONLY, True),
        ("tiago_dual", 0, True, ARM_ONLY, True),
    ],
)
def test_a_hand_sent_through_the_trunk(
    robot: str, mode: int, hold: bool, selection: dict[str, bool] | None, smooth: bool
) -> None:
    on, _ = _check_pair(robot, mode, RIGHT, hold, right_hand_through_trunk, selection=selection)
    if smooth:
        _no_chatter(on, robot)
    # the hand slides along the obstacle toward its target: it keeps moving (no freeze)
    travel = np.linalg.norm(on.xyzr[-1][:3] - on.xyzr[0][:3])
    assert travel > 50.0, travel


@pytest.mark.parametrize(
    ("robot", "mode", "hold", "selection"),
    [("smartpal5", 0, True, None), ("smartpal5", 0, False, None), ("tiago_pro", 0, True, None)],
)
def test_a_hand_sent_into_the_vehicle(
    robot: str, mode: int, hold: bool, selection: dict[str, bool] | None
) -> None:
    on, _ = _check_pair(robot, mode, RIGHT, hold, right_hand_into_vehicle, selection=selection)
    _no_chatter(on, robot)


@pytest.mark.parametrize(
    ("robot", "mode", "hold", "selection"),
    [
        ("smartpal5", 0, True, ARM_ONLY),
        ("smartpal5", 0, False, ARM_ONLY),
        ("pr2", 0, True, ARM_ONLY),
    ],
)
def test_a_hand_sent_across_to_the_other_shoulder(
    robot: str, mode: int, hold: bool, selection: dict[str, bool]
) -> None:
    on, _ = _check_pair(robot, mode, RIGHT, hold, right_hand_to_left_shoulder, selection=selection)
    _no_chatter(on, robot)


@pytest.mark.parametrize(("robot", "mode"), [("smartpal5", 1), ("smartpal5", 2), ("tiago_dual", 1)])
def test_an_elbow_swung_into_the_body(robot: str, mode: int) -> None:
    on, _ = _check_pair(robot, mode, RIGHT, False, right_elbow_inward)
    _no_chatter(on, robot)
    if mode == 1:  # the kept hand does not move while the elbow stops short of the body
        drift = max(pose_error(x[:12], on.xyzr[0][:12])[0] for x in on.xyzr)
        assert drift <= 0.5, drift


def _drive_inside(
    robot: str,
    mode: int,
    hold: bool,
    selection: dict[str, bool] | None,
    targets: Targets,
    inside_mm: float = 10.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Drive ``robot``'s right arm (without avoidance) along ``targets`` until its smallest
    distance is below ``inside_mm``: returns that configuration and its xyzR (port units)."""
    r = _robot(robot)
    free = rd.RedundancySolutionCore(DT, robot=r, config=rd.CoreConfig(collision_avoidance=False))
    first = free.execute(r.home_port(), IDENTITY24)
    loop = ClosedLoop(free, r.home_port())
    assert free.select_mode(mode, RIGHT, hold).ok
    if selection is not None:
        assert free.select_redundancy(selection).ok
    start_x = np.asarray(first.xyzR_out, dtype=float)
    start_r = np.asarray(first.redun_cur_out, dtype=float)
    goal_x, goal_r = targets(free, start_x, start_r)
    out = first
    for k in range(400):
        s = quintic((k + 1) / 250)
        r_ref = None if goal_r is None else start_r + s * (goal_r - start_r)
        out = loop.step(start_x + s * (goal_x - start_x), r_ref)
        if out.min_distance_mm < inside_mm:
            break
    assert out.min_distance_mm < inside_mm, out.min_distance_mm
    return loop.q.copy(), np.asarray(out.xyzR_out, dtype=float)


@pytest.mark.parametrize(
    ("robot", "mode", "hold", "selection", "targets", "still"),
    [
        # mode 1, the right hand kept: the elbow swung into the torso; the arm's self-motion
        # frees it and the kept hand stays
        ("smartpal5", 1, False, None, right_elbow_inward, slice(0, 12)),
        # mode 0 with HOLD of the left hand, the right arm alone driven through the trunk: the
        # right hand (level 2) gives way, the held left hand (no conflict) stays exactly
        ("smartpal5", 0, True, ARM_ONLY, right_hand_through_trunk, slice(12, 24)),
        # TIAGo++ and PR2: the same, the arm's neighbouring links near the body too (rows
        # nearly parallel to the binding one, kept as inequalities by the lower levels)
        ("tiago_dual", 0, True, ARM_ONLY, right_hand_through_trunk, slice(12, 24)),
        ("pr2", 0, True, ARM_ONLY, right_hand_through_trunk, slice(12, 24)),
    ],
)
def test_an_arm_inside_the_margin_is_pushed_out(
    robot: str,
    mode: int,
    hold: bool,
    selection: dict[str, bool] | None,
    targets: Targets,
    still: slice,
) -> None:
    """An arm inside the safety margin: driven without avoidance until it is 10 mm or less from
    the body, then held at the pose it reached by a core with avoidance. Level 0's rows push it
    out (their damper rate is positive inside d_safe) and near-duplicate rows (several pairs
    between the arm and the body, neighbouring links) do not fight: the distance only grows
    and is back to d_safe − 1 mm within 100 cycles (the damper's time constant is
    (d_influence − d_safe)/ξ = 0.16 s), stays there, ``collision_limited`` says so while it
    recovers, and the hand that does not conflict stays where it is (HOLD strict). The
    harness checks joint and velocity limits every cycle. Without avoidance the same run
    stays inside the margin."""
    inside, kept = _drive_inside(robot, mode, hold, selection, targets)

    def rerun(avoid: bool) -> Run:
        config = rd.CoreConfig(collision_avoidance=avoid)
        core = rd.RedundancySolutionCore(DT, robot=_robot(robot), config=config)
        held = ClosedLoop(core, inside)
        assert core.select_mode(mode, RIGHT, hold).ok
        if selection is not None:
            assert core.select_redundancy(selection).ok
        record = Run()
        for _ in range(200):
            o = held.step(kept, None)
            record.min_mm.append(o.min_distance_mm)
            record.limited.append(o.collision_limited)
            record.xyzr.append(np.asarray(o.xyzR_out))
            record.status.append(np.asarray(o.status_out))
        return record

    on, off = rerun(True), rerun(False)
    assert on.min_mm[0] < SAFE_MM - MARGIN_MM
    assert min(on.min_mm) >= on.min_mm[0] - 1e-6
    back = next((k for k, m in enumerate(on.min_mm) if m >= SAFE_MM - MARGIN_MM), None)
    assert back is not None and back <= 100, (back, on.min_mm[-1])
    assert min(on.min_mm[back:]) >= SAFE_MM - MARGIN_MM, min(on.min_mm[back:])
    # the output says the constraint bound the step, on every cycle of the recovery where the
    # step did not move the arm out on its own (the moving hand's task may, in mode 0)
    rising = [b > a for a, b in zip(on.min_mm[1:back], on.min_mm[2 : back + 1], strict=True)]
    assert on.limited[1] and all(
        lim or up for lim, up in zip(on.limited[1:back], rising, strict=True)
    )
    drift = max(pose_error(x[still], kept[still])[0] for x in on.xyzr)
    assert drift <= 0.5, drift
    assert max(off.min_mm) < SAFE_MM - MARGIN_MM, max(off.min_mm)


def test_both_implementations_agree_under_the_constraint() -> None:
    """The reference step and the compiled cycle in lockstep while the constraint binds."""
    a = run("smartpal5", 0, DUAL, False, both_hands_to_one_point, True, cycles=300)
    b = run(
        "smartpal5",
        0,
        DUAL,
        False,
        both_hands_to_one_point,
        True,
        cycles=300,
        implementation="reference",
    )
    assert any(a.limited)
    assert np.abs(np.array(a.q) - np.array(b.q)).max() < 1e-7
    assert np.abs(np.array(a.min_mm) - np.array(b.min_mm)).max() < 1e-6


@pytest.mark.parametrize(
    ("name", "depth", "within"),
    # TIAGo++ and PR2 start deeper (4.0 and 2.3 mm from the vehicle; SmartPal5 17.6 mm)
    [("smartpal5", 0.6, 50), ("tiago_dual", 0.6, 60), ("pr2", 0.6, 150)],
)
def test_a_held_hand_gives_way_to_the_collision(name: str, depth: float, within: int) -> None:
    """A held hand against a collision: the collision wins and the status says so.

    The left gripper is driven (without avoidance) into the vehicle's margin (to 10 mm or
    less, ``depth`` of the way from home to the vehicle's centre at most); then a core
    with avoidance moves the right arm (mode 0, RIGHT, HOLD of the left hand) with the body
    locked, so only the left arm can free its gripper — and it can only by moving the held hand
    itself (its 7 joints, less the 6 of the hold, cannot move the gripper's shape). Level 0
    outranks the hold: the distance grows back to d_safe, the held hand drifts off its pose,
    ``collision_limited`` and ``status_out[0] = 0`` (the held hand is not where it should be)
    say so. Without avoidance the same run stays inside the margin with the hand held.
    Back to d_safe − 1 mm within ``within`` cycles (SmartPal5: 50, TIAGo++: 60, PR2: 150)."""
    robot = _robot(name)
    off = rd.CoreConfig(collision_avoidance=False)
    free = rd.RedundancySolutionCore(DT, robot=robot, config=off)
    first = free.execute(robot.home_port(), IDENTITY24)
    loop = ClosedLoop(free, robot.home_port())
    assert free.select_mode(0, LEFT, True).ok
    assert free.select_redundancy({"left_elbow": True}).ok  # the left arm alone
    start = np.asarray(first.xyzR_out, dtype=float)
    centre = _shape_centre(free, "base_link")
    goal = start.copy()
    goal[12:15] = (start[12] + depth * (centre[0] - start[12]), start[13], centre[2])
    out = first
    for k in range(400):  # until the gripper is well inside the margin (not through the shell)
        out = loop.step(start + quintic((k + 1) / 250) * (goal - start), None)
        if out.min_distance_mm < 10.0:
            break
    assert out.min_distance_mm < SAFE_MM - MARGIN_MM, out.min_distance_mm
    left = set(robot.collision.links) - {"base_link", robot.trunk_frame}
    assert out.closest_pair is not None and "base_link" in out.closest_pair
    assert any(link in left for link in out.closest_pair), out.closest_pair
    inside, kept = loop.q.copy(), np.asarray(out.xyzR_out, dtype=float)

    def hold(avoid: bool) -> Run:
        config = rd.CoreConfig(collision_avoidance=avoid)
        core = rd.RedundancySolutionCore(DT, robot=robot, config=config)
        held = ClosedLoop(core, inside)
        assert core.select_mode(0, RIGHT, True).ok  # the right arm moves, the left hand held
        assert core.select_redundancy(ARM_ONLY).ok  # the body locked
        record = Run()
        for _ in range(200):
            o = held.step(kept, None)
            record.min_mm.append(o.min_distance_mm)
            record.limited.append(o.collision_limited)
            record.xyzr.append(np.asarray(o.xyzR_out))
            record.status.append(np.asarray(o.status_out))
        return record

    on, without = hold(True), hold(False)
    # HOLD latches the left hand where the first cycle finds it (``kept`` is the pose the last
    # cycle of the drive was solved from, one step earlier)
    latched = on.xyzr[0]
    assert np.array_equal(latched, without.xyzr[0])
    # the collision wins: back to d_safe, never closer than at the start
    assert min(on.min_mm) >= on.min_mm[0] - 1e-6
    assert on.min_mm[-1] >= SAFE_MM - MARGIN_MM, on.min_mm[-1]
    assert all(m >= SAFE_MM - MARGIN_MM for m in on.min_mm[within:]), min(on.min_mm[within:])
    # ... and the held hand gives way (the right hand, free, stays)
    drift = [pose_error(x[12:24], latched[12:24])[0] for x in on.xyzr]
    assert drift[-1] > 1.0, drift[-1]
    assert max(pose_error(x[:12], kept[:12])[0] for x in on.xyzr) <= 0.5
    # the output says so: the constraint bound, the held hand is off its pose (not converged)
    assert all(on.limited[:within])
    assert all(s[0] == 0.0 for s in on.status[10:]), [s[0] for s in on.status]
    # without avoidance the hand is held inside the margin: the same run collides
    assert max(without.min_mm) < SAFE_MM - MARGIN_MM, max(without.min_mm)
    assert not any(without.limited)
    held_drift = max(pose_error(x[12:24], latched[12:24])[0] for x in without.xyzr)
    assert held_drift <= 0.1, held_drift
    assert all(s[0] == 1.0 for s in without.status[10:])
