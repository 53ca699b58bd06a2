"""load_robot on every shipped robot and on a synthetic one: names and units of the ports, the
joints' limits from the URDF, the home pose, and the control points against Pinocchio's forward
kinematics of the URDF itself (the added base composed by hand)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription, SlotKind, load_robot, shipped_robots
from redundancy.model.packages import package_roots, resolve_package_uri

from .robot_files import synthetic_robot, write_robot

SHIPPED = ("pr2", "smartpal5", "tiago_dual", "tiago_pro")


@pytest.fixture(scope="module", params=[*SHIPPED, "synthetic"])
def robot(request: pytest.FixtureRequest, synthetic: RobotDescription) -> RobotDescription:
    name = str(request.param)
    return synthetic if name == "synthetic" else load_robot(name)


def test_the_shipped_robots() -> None:
    assert shipped_robots() == SHIPPED
    assert load_robot().name == "SmartPal5"


def test_example_robot_data_is_an_installed_package_not_a_copy() -> None:
    (root,) = package_roots("example-robot-data")[:1]
    assert root.parts[-3:] == ("cmeel.prefix", "share", "example-robot-data")
    path = resolve_package_uri("package://example-robot-data/robots/pr2_description/urdf/pr2.urdf")
    assert path.is_file() and root in path.parents
    assert load_robot("pr2").urdf_path == path
    shipped_dir = Path(load_robot().source).parent
    assert not list(shipped_dir.rglob("*.urdf"))[1:], "only SmartPal5's URDF is shipped"


def _urdf_hand_poses(robot: RobotDescription, x: np.ndarray) -> list[np.ndarray]:
    """Hand poses from Pinocchio's model of the URDF alone, at virtual-model vector ``x`` (SI)."""
    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    data = model.createData()
    q = robot.home_configuration(model)
    for slot in robot.slots:
        for joint, coef in slot.drives:
            if model.existJointName(joint):
                j = model.joints[model.getJointId(joint)]
                value = coef * x[slot.index]
                if j.nq == 2:
                    q[j.idx_q : j.idx_q + 2] = (math.cos(value), math.sin(value))
                else:
                    q[j.idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    base = np.eye(4)
    if robot.added_base is not None:
        bx, by, bt = (x[robot.index(n)] for n in robot.added_base.names)
        base[:2, :2] = [[math.cos(bt), -math.sin(bt)], [math.sin(bt), math.cos(bt)]]
        base[:2, 3] = (bx, by)
    return [base @ data.oMf[model.getFrameId(arm.hand)].homogeneous for arm in robot.arms.values()]


def test_control_points_match_pinocchio_forward_kinematics(robot: RobotDescription) -> None:
    kin = Kinematics(robot)
    lower, upper, _ = robot.active_limits
    lower, upper = np.maximum(lower, -3.0), np.minimum(upper, 3.0)
    rng = np.random.default_rng(9)
    for _ in range(20):
        x = robot.home_virtual()
        x[list(robot.active)] = rng.uniform(lower, upper)
        expected = _urdf_hand_poses(robot, x)
        kin.update(x)
        for a in range(len(robot.arms)):
            np.testing.assert_allclose(kin.control_point[a], expected[a], atol=1e-12)
        kin.update_compiled(x)
        for a in range(len(robot.arms)):
            np.testing.assert_allclose(kin.control_point[a], expected[a], atol=1e-12)


def test_port_names_follow_the_format(robot: RobotDescription) -> None:
    base = robot.added_base.names if robot.added_base is not None else ()
    if robot.name == "SmartPal5":
        assert robot.slot_names[:6] == (
            "vehicle_x", "vehicle_y", "vehicle_theta", "waist_rx", "waist_ry", "waist_rz"
        )  # fmt: skip
        assert robot.slot_names[6:] == (
            *(f"right_j{i}" for i in range(1, 8)),
            *(f"left_j{i}" for i in range(1, 8)),
            "neck_j1", "neck_j2", "neck_j3",
        )  # fmt: skip
        assert robot.slots[robot.index("neck_j3")].kind is SlotKind.DUMMY
        assert robot.redundant_names == (
            *robot.slot_names[:6], "right_elbow", "left_elbow"
        )  # fmt: skip
        return
    torso = [s.name for s in robot.slots if s.kind is SlotKind.WAIST]
    arms = [j for arm in robot.arms.values() for j in arm.joints]
    passthrough = [s.name for s in robot.slots if s.kind is SlotKind.PASSTHROUGH]
    assert robot.slot_names == (*base, *torso, *arms, *passthrough)
    elbows = [f"{side}_elbow" for side, arm in robot.arms.items() if arm.has_swivel]
    assert robot.redundant_names == (*base, *torso, *elbows)
    for slot in robot.slots:
        for joint, _ in slot.drives:
            kind = robot.joints[joint].type
            assert slot.unit == ("mm" if kind == "prismatic" else "deg"), slot
    if base:
        assert [robot.slot(n).unit for n in base] == ["mm", "mm", "deg"]


def test_continuous_joints_are_unbounded_angles() -> None:
    pr2 = load_robot("pr2")
    lower, upper, velocity = pr2.active_limits
    for name in ("r_forearm_roll_joint", "l_wrist_roll_joint"):
        assert pr2.joints[name].type == "continuous"
        k = pr2.active_index(name)
        assert (lower[k], upper[k]) == (-math.inf, math.inf)
        assert velocity[k] == pytest.approx(3.6)
        assert pr2.slot(name).unit == "deg"
    k = pr2.active_index("torso_lift")
    assert (lower[k], upper[k], velocity[k]) == pytest.approx((0.0, 0.31, 0.013))
    assert pr2.slot("torso_lift").unit == "mm"


def test_bases() -> None:
    assert {n: load_robot(n).base_kind for n in SHIPPED} == {
        "pr2": "holonomic",
        "smartpal5": "holonomic",
        "tiago_dual": "differential",
        "tiago_pro": "holonomic",
    }
    tiago = load_robot("tiago_dual")
    assert tiago.vehicle is not None and tiago.vehicle.wheels == ()
    _, _, velocity = tiago.active_limits
    assert velocity[list(tiago.active_vehicle)].tolist() == pytest.approx([1.0, 1.0, math.pi / 3])


def test_fixed_base_has_no_base_axes(synthetic: RobotDescription) -> None:
    assert synthetic.base_kind == "fixed" and synthetic.vehicle is None
    assert synthetic.redundant_names == ("lift", "yaw", "pitch", "right_elbow", "left_elbow")
    assert synthetic.n_active == 3 + 12


def test_home_is_comfortable(robot: RobotDescription) -> None:
    """Home within the limits (10 % margin on the arms), hands in front of the shoulders, elbows
    bent and the arms well conditioned."""
    kin = Kinematics(robot)
    x = robot.home_virtual()
    kin.update(x)
    lower, upper, _ = robot.active_limits
    for side in robot.arms:
        cols = list(robot.active_arm(side))
        values = x[[robot.active[c] for c in cols]]
        lo, hi = lower[cols], upper[cols]
        bounded = np.isfinite(hi - lo)
        margin = np.minimum(values - lo, hi - values)[bounded] / (hi - lo)[bounded]
        assert margin.min() > 0.1, (side, margin)
    for a in range(len(robot.arms)):
        S, E, W = kin.points[a]
        hand = kin.control_point[a][:3, 3]
        assert hand[0] > S[0] + 0.1, "hand in front of the shoulder"
        u = (W - S) / np.linalg.norm(W - S)
        assert np.linalg.norm((E - S) - ((E - S) @ u) * u) > 0.05, "elbow bent"
        J = kin.control_point_jacobian[a][:, list(robot.active_arm(list(robot.arms)[a]))]
        s = np.linalg.svd(J, compute_uv=False)
        assert s[-1] / s[0] > 0.02
    np.testing.assert_array_equal(robot.home_port(), np.round(x / robot.to_si, 9))


def test_numbers_in_scientific_notation_are_numbers(tmp_path: Path) -> None:
    """Robot, system and scenario files share one YAML loader that reads ``1e-2`` as a number
    (PyYAML's YAML 1.1 reads it as a string, which the schema would refuse)."""
    import yaml

    from redundancy._yaml import Loader

    assert yaml.load("[1e-3, 2E5, -1.5e+2, .inf, 7]", Loader=Loader) == [
        1e-3, 2e5, -150.0, float("inf"), 7,
    ]  # fmt: skip
    doc = synthetic_robot()
    doc["home"]["torso_lift_joint"] = 0.125
    path = write_robot(tmp_path, doc)
    text = path.read_text()
    assert "torso_lift_joint: 0.125" in text
    path.write_text(text.replace("torso_lift_joint: 0.125", "torso_lift_joint: 125e-3"))
    robot = load_robot(path)
    assert robot.home_port()[robot.index("lift")] == pytest.approx(125.0)  # mm
