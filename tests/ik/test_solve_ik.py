"""rd.solve_ik: reach of random reachable targets (a seeded version of the benchmark), limits,
masks, held elbows, frames, determinism and bad arguments."""

from __future__ import annotations

import math

import numpy as np
import pytest

import redundancy as rd
from redundancy.apps.reach_trials import ik_reach, pose_errors
from redundancy.ik import ik_solver, random_targets
from redundancy.kinematics import Kinematics, OriginalFrame

RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL


def _targets_si(xyzr: np.ndarray) -> np.ndarray:
    T = np.zeros((2, 4, 4))
    for a in range(2):
        b = xyzr[12 * a : 12 * a + 12]
        T[a] = np.eye(4)
        T[a, :3, :3] = b[3:].reshape(3, 3)
        T[a, :3, 3] = b[:3] * 1e-3
    return T


def _errors(robot: rd.RobotDescription, q: np.ndarray, xyzr: np.ndarray) -> np.ndarray:
    """(arms × 2): position [m] and rotation [rad] errors of the control points at q (port)."""
    return pose_errors(Kinematics(robot), q * robot.to_si, _targets_si(xyzr))


@pytest.mark.parametrize("name", rd.shipped_robots())
@pytest.mark.parametrize("type_", [RIGHT, DUAL], ids=["right", "dual"])
def test_seeded_random_targets_are_all_solved_within_limits(name: str, type_: rd.RightLeft) -> None:
    result = ik_reach(rd.load_robot(name), 50, type_, seed=11)
    assert result.rate == 1.0, result.failures  # 50/50 (the benchmark: ≥ 99.9 % of 10,000)


def test_the_result_puts_the_hands_on_the_targets_within_the_limits() -> None:
    robot = rd.load_robot()
    _, poses = random_targets(robot, 3, seed=5)
    lower, upper, _ = robot.active_limits
    active = list(robot.active)
    for xyzr in poses:
        res = rd.solve_ik(robot, xyzr)
        assert res.success and bool(res)
        err = _errors(robot, res.q, xyzr)
        assert err[:, 0].max() <= 1e-6 and err[:, 1].max() <= 1e-5
        assert res.position_error_mm <= 1e-3 and res.angle_error_deg <= math.degrees(1e-5)
        x = res.q[active] * robot.to_si[active]
        assert np.all(x >= lower) and np.all(x <= upper)
        assert res.iterations >= 1 and res.restarts >= 0 and res.time_s > 0


def test_one_hand_leaves_the_other_arm_and_the_unselected_axes_where_they_were() -> None:
    robot = rd.load_robot()
    _, poses = random_targets(robot, 1, seed=2)
    start = robot.home_port()
    mask = {"right_elbow": True, "vehicle_x": True, "vehicle_y": True}  # θ, waist ry: not used
    res = rd.solve_ik(robot, poses[0], RIGHT, q_start=start, mask=mask)
    assert res.success
    fixed = [*robot.arm_slots("left"), robot.index("vehicle_theta"), robot.index("waist_ry")]
    np.testing.assert_array_equal(res.q[fixed], start[fixed])
    assert _errors(robot, res.q, poses[0])[0, 0] <= 1e-6


def test_an_unselected_elbow_keeps_its_angle() -> None:
    robot = rd.load_robot()
    kin = Kinematics(robot)
    start = robot.home_port()
    kin.update(start * robot.to_si)
    psi0 = float(kin.swivel[0])
    out = rd.RedundancySolutionCore().current_values(start)
    assert out is not None
    xyzr = out[0].copy()
    xyzr[:3] += [60.0, -40.0, 30.0]  # the right hand 78 mm away, same orientation
    res = rd.solve_ik(robot, xyzr, RIGHT, start, mask={"right_elbow": False, "vehicle_x": True})
    assert res.success and res.elbow_error_deg <= math.degrees(1e-5)
    kin.update(res.q * robot.to_si)
    assert abs(float(kin.swivel[0]) - psi0) <= 1e-5
    held = rd.solve_ik(robot, xyzr, RIGHT, start, mask={"vehicle_x": True}, elbows_deg={"right": 5})
    kin.update(held.q * robot.to_si)
    assert held.success and abs(math.degrees(float(kin.swivel[0])) - 5.0) <= 1e-3


def test_same_seed_same_result_and_restarts_help() -> None:
    robot = rd.load_robot()
    _, poses = random_targets(robot, 1, seed=3)
    a = rd.solve_ik(robot, poses[0], DUAL, seed=7)
    b = rd.solve_ik(robot, poses[0], DUAL, seed=7)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.restarts == b.restarts
    # from a start folded into the limits with one descent only, then with restarts
    start = robot.home_port()
    for s in robot.arm_slots("right"):
        start[s] = robot.slot_limits[0][s] / robot.to_si[s]
    one = rd.solve_ik(robot, poses[0], RIGHT, start, max_restarts=0, max_iterations=3)
    assert not one.success and one.restarts == 0 and one.position_error_mm > 0
    many = rd.solve_ik(robot, poses[0], RIGHT, start)
    assert many.success


def test_an_unreachable_target_fails_honestly() -> None:
    robot = rd.load_robot()
    _, poses = random_targets(robot, 1, seed=4)
    far = poses[0].copy()
    far[2] += 3000.0  # the right hand 3 m higher
    res = rd.solve_ik(robot, far, RIGHT, max_restarts=3)
    assert not res.success and res.position_error_mm > 1000.0 and res.restarts == 3


def test_targets_in_a_shifted_original_frame() -> None:
    robot = rd.load_robot()
    _, poses = random_targets(robot, 1, seed=6)
    frame = OriginalFrame(1.0, -0.5, math.radians(30))
    start = robot.home_port()
    start[robot.index("vehicle_x")], start[robot.index("vehicle_y")] = 1000.0, -500.0
    start[robot.index("vehicle_theta")] = 30.0
    res = rd.solve_ik(robot, poses[0], DUAL, start, frame=frame)
    assert res.success
    core = rd.RedundancySolutionCore()
    core.execute(start, poses[0])
    assert core.reset_original_frame().ok  # O = the vehicle frame at start = frame
    values = core.current_values(res.q)
    assert values is not None
    err = np.abs(values[0] - poses[0])
    assert err.max() <= 1e-3  # mm and rotation entries


def test_the_named_robot_and_the_cached_solver() -> None:
    assert ik_solver("pr2") is ik_solver("pr2")
    robot = rd.load_robot("tiago_dual")
    assert ik_solver(robot) is ik_solver(robot)
    _, poses = random_targets(robot, 1, seed=1)
    assert rd.solve_ik("tiago_dual", poses[0]).success


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"xyzR": [0.0] * 24}, "xyzR"),
        ({"xyzR": [1.0] * 23}, "xyzR"),
        ({"type": 5}, "type"),
        ({"type": True}, "type"),
        ({"q_start": [0.0] * 3}, "q_start"),
        ({"q_start": [float("nan")] * 23}, "q_start"),
        ({"mask": {"no_such_axis": True}}, "mask"),
        ({"mask": {"vehicle_x": 1}}, "mask"),
    ],
)
def test_bad_arguments_are_refused_with_their_name(kwargs: dict, message: str) -> None:  # type: ignore[type-arg]
    robot = rd.load_robot()
    _, poses = random_targets(robot, 1, seed=1)
    args = {"xyzR": poses[0], **kwargs}
    with pytest.raises(ValueError, match=message):
        rd.solve_ik(robot, **args)


def test_redundancy_reach_prints_the_table(capsys: pytest.CaptureFixture[str]) -> None:
    from redundancy.apps.cli import main

    assert main(["reach", "--robot", "pr2", "--n", "2", "--ik-n", "5", "--duration", "3"]) == 0
    out = capsys.readouterr().out
    assert "| robot | what | reached |" in out
    assert "closed loop DUAL" in out and "solve_ik RIGHT" in out and "solve_ik DUAL" in out
    assert "5/5" in out and "cycles of" in out
    assert main(["reach", "--n", "-1"]) == 2


@pytest.mark.parametrize("name", ["smartpal5", "tiago_dual"])
def test_clearance_rejects_solutions_in_self_collision(name: str) -> None:
    from redundancy.kinematics.collision import CollisionKinematics

    robot = rd.load_robot(name)
    solver = ik_solver(robot)
    kin = Kinematics(robot)
    collision = CollisionKinematics(robot, kin.pin, 0.1)
    _, poses = random_targets(robot, 30, seed=4)

    def distance(q: np.ndarray) -> float:
        kin.update(q * robot.to_si)
        collision.update_pinocchio(kin.data)
        return collision.min_distance

    rejected = 0
    for k in range(30):
        free = solver.solve(poses[k], DUAL, seed=k, timeout_s=math.inf, clearance=0.03)
        assert free.success, k  # the targets themselves are 30 mm clear: solutions exist
        d = distance(free.q)
        assert d >= 0.03 and free.min_distance_mm == pytest.approx(d * 1e3)
        plain = solver.solve(poses[k], DUAL, seed=k, timeout_s=math.inf)
        assert math.isinf(plain.min_distance_mm)  # not checked
        rejected += int(plain.success and distance(plain.q) < 0.03)
    assert rejected > 0  # without the clearance some solutions are in (or near) collision
    with pytest.raises(ValueError, match="clearance"):
        solver.solve(poses[0], DUAL, clearance=0.5)


def test_from_start_false_finds_another_solution_deterministically() -> None:
    robot = rd.load_robot("smartpal5")
    solver = ik_solver(robot)
    _, poses = random_targets(robot, 1, seed=5)
    near = solver.solve(poses[0], DUAL, seed=1)
    far = solver.solve(poses[0], DUAL, seed=1, from_start=False)
    again = solver.solve(poses[0], DUAL, seed=1, from_start=False)
    assert near.success and far.success
    assert not np.allclose(near.q, far.q, atol=1e-3)
    np.testing.assert_array_equal(far.q, again.q)
