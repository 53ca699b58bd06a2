"""The MuJoCo model of every shipped robot (and a synthetic fixed-base one) compiled from its
URDF: base joints where the robot file adds them, meshes, servos, and the hand frames against
Pinocchio's forward kinematics after the simulator has been driven there."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from redundancy.components.controller_model import JointMap, drive_of
from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription, load_robot
from redundancy.sim import Simulator, sim_joints
from redundancy.sim.mjcf import SERVO_SUFFIX, prepare_urdf
from tests.robots import ALL_ROBOTS, robot_named

FK_TOLERANCE_M = 1e-3  # the brief's bound; the models agree to ~1e-12 m


@pytest.fixture(scope="module", params=ALL_ROBOTS)
def robot(request: pytest.FixtureRequest) -> Any:
    return robot_named(request.param)


@pytest.fixture(scope="module")
def simulators(robot: RobotDescription) -> dict[str, Simulator]:
    return {
        "high_gain": Simulator(robot, mode="high_gain"),
        "dynamic": Simulator(robot, mode="dynamic"),
    }


def real_of(robot: RobotDescription, q_virtual: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The real joints of a virtual configuration (SI) and the vehicle pose (the controller's
    map)."""
    joint_map = JointMap(robot, drive_of(robot))
    q_real = joint_map.real_of(q_virtual, np.zeros(robot.n_real))
    pose = q_virtual[joint_map.vehicle] if len(joint_map.vehicle) else np.zeros(3)
    return q_real, pose


def configurations(robot: RobotDescription, n: int, seed: int = 7) -> list[np.ndarray]:
    """Home and ``n − 1`` random virtual configurations near it (within the joint ranges; the
    base moved by up to 0.5 m and 30°)."""
    rng = np.random.default_rng(seed)
    lower, upper, _ = robot.slot_limits
    out = [robot.home_virtual()]
    for _ in range(n - 1):
        q = robot.home_virtual().copy()
        for i in robot.active:
            q[i] = rng.uniform(max(lower[i], q[i] - 0.4), min(upper[i], q[i] + 0.4))
        out.append(q)
    return out


def hand_errors(robot: RobotDescription, sim: Simulator, q_virtual: np.ndarray) -> list[float]:
    """Distance [m] between each hand frame in MuJoCo and in Pinocchio (odometry frame)."""
    kin = Kinematics(robot)
    kin.update(q_virtual)
    errors = []
    for i, arm in enumerate(kin.arm_names):
        position, rotation = sim.body_pose(robot.arms[arm].hand)
        T = kin.control_point[i]
        errors.append(float(np.linalg.norm(position - T[:3, 3])))
        np.testing.assert_allclose(rotation, T[:3, :3], atol=1e-6)
    return errors


def test_the_model_has_the_robot_files_base(
    robot: RobotDescription, simulators: dict[str, Simulator]
) -> None:
    sim = simulators["high_gain"]
    names = {sim.model.joint(i).name for i in range(sim.model.njnt)}
    joints = sim_joints(robot)
    if robot.vehicle is None:
        assert joints.base is None and joints.added_base is None and not joints.vehicle
        assert not names & {"base_x", "base_y", "base_theta"}
        assert sim.vehicle_pose() == (0.0, 0.0, 0.0)
    elif robot.added_base is not None:  # added: on the URDF's root body, as real slots
        root = sim.model.body(sim.model.jnt_bodyid[sim.model.joint("base_x").id])
        assert root.parentid[0] == 0  # a child of the world: the URDF's root link
        kinds = [sim.model.jnt_type[sim.model.joint(n).id] for n in robot.base_names]
        assert kinds == [mujoco.mjtJoint.mjJNT_SLIDE] * 2 + [mujoco.mjtJoint.mjJNT_HINGE]
        assert sim.joint_names[:3] == robot.base_names
        assert not joints.vehicle  # no drive: not set by pose
    else:  # SmartPal5: the URDF's own planar chain, set from the wheel odometry
        assert joints.vehicle == (robot.vehicle.x, robot.vehicle.y, robot.vehicle.theta)
    servoed = {sim.model.actuator(i).name.removesuffix(SERVO_SUFFIX) for i in range(sim.model.nu)}
    assert set(joints.driven) <= servoed
    assert {name for name, _ in joints.held} <= servoed  # fingers, casters: held at home


def test_meshes_mujoco_cannot_read_are_converted() -> None:
    robot = load_robot("tiago_dual")
    tiago = prepare_urdf(robot.urdf_path)
    # TIAGo++'s Collada files (collision meshes) become triangles; nothing is left out
    assert "arm_1_collision.dae" in tiago.converted and not tiago.dropped and not tiago.replaced
    assert "package://" not in tiago.xml
    model = Simulator(robot).model
    sizes = {model.mesh(i).name: int(model.mesh_vertnum[i]) for i in range(model.nmesh)}
    assert sizes["arm_1_collision"] > 100  # the Collada file's vertices
    assert not prepare_urdf(load_robot("smartpal5").urdf_path).repaired  # SmartPal5 unchanged
    pr2 = prepare_urdf(load_robot("pr2").urdf_path)
    assert not pr2.dropped and not pr2.replaced  # PR2's meshes are all STL
    model = Simulator(load_robot("pr2")).model
    assert model.nmesh > 20  # the meshes are kept


@pytest.mark.parametrize("mode", ["high_gain", "dynamic"])
def test_hand_frames_match_pinocchio_after_servoing(
    robot: RobotDescription, simulators: dict[str, Simulator], mode: str
) -> None:
    sim = simulators[mode]
    for q_virtual in configurations(robot, 4 if mode == "high_gain" else 2):
        q_real, pose = real_of(robot, q_virtual)
        if mode == "high_gain":
            sim.reset()  # from the zero pose: the step must take it there
            if sim.joints.vehicle:
                sim.set_vehicle_pose(*pose)
            sim.step(q_real, None, None, 0.01)
        else:  # start there and servo for 0.3 s against gravity
            sim.reset(q=q_real, vehicle_pose=tuple(pose))
            for _ in range(30):
                if sim.joints.vehicle:
                    sim.set_vehicle_pose(*pose)
                sim.step(q_real, None, None, 0.01)
        errors = hand_errors(robot, sim, q_virtual)
        assert max(errors) <= FK_TOLERANCE_M, (robot.name, mode, errors)
        if mode == "high_gain":
            assert max(errors) < 1e-9  # imposed: the same kinematics
            np.testing.assert_allclose(sim.q_cur(), q_real, atol=1e-12)


def test_an_unreadable_visual_mesh_is_replaced_by_the_collision_geometry(tmp_path: Path) -> None:
    from tests.model.robot_files import SYNTHETIC_URDF

    (tmp_path / "broken.dae").write_text("<not collada/>")
    urdf = SYNTHETIC_URDF.replace(
        '<link name="pedestal">',
        '<link name="pedestal"><visual><geometry><mesh filename="broken.dae"/></geometry>'
        '</visual><collision><geometry><box size="0.3 0.3 0.5"/></geometry></collision>',
    )
    path = tmp_path / "robot.urdf"
    path.write_text(urdf)
    prepared = prepare_urdf(path)
    assert prepared.replaced == ("pedestal: broken.dae",) and not prepared.converted
    assert "broken.dae" not in prepared.xml


def test_a_robot_file_with_a_missing_mesh_names_it(tmp_path: Path) -> None:
    from tests.model.robot_files import SYNTHETIC_URDF

    urdf = SYNTHETIC_URDF.replace(
        '<link name="pedestal">',
        '<link name="pedestal"><visual><geometry><mesh filename="package://no-such-package/m.stl"/>'
        "</geometry></visual>",
    )
    path = tmp_path / "robot.urdf"
    path.write_text(urdf)
    with pytest.raises(Exception, match="no-such-package"):
        prepare_urdf(path)
