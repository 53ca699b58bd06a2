"""The viewer's geometry: URDF visuals, quaternions, link poses against the core's kinematics."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from redundancy.apps.demo import comfortable_pose
from redundancy.apps.viewer.geometry import (
    RobotPoser,
    matrix_to_wxyz,
    planar_transform,
    read_visuals,
    rpy_matrix,
    wxyz_to_matrix,
)
from redundancy.kinematics import Kinematics
from redundancy.model import load_robot

ROBOT = load_robot()


def test_every_primitive_visual_of_the_urdf_is_read() -> None:
    visuals = read_visuals(ROBOT.urdf_path)
    kinds = {v.kind for v in visuals}
    assert kinds == {"box", "cylinder", "sphere"}
    links = {v.link for v in visuals}
    for link in (
        "base_link",
        "lumbar_upper_link",
        "r_arm_j3_link",
        "l_gripper_link",
        "odv_j1_link",
        "camera_link",
        "r_gripper_thumb_link",
    ):
        assert link in links
    base = [v for v in visuals if v.link == "base_link"]
    assert base[0].size == pytest.approx((0.613, 0.555, 0.515))
    assert base[0].origin[:3, 3] == pytest.approx((-0.0695, 0.0, 0.2875))
    assert base[0].rgba == pytest.approx((0.85, 0.85, 0.88, 1.0))  # material "shell"
    wheel = next(v for v in visuals if v.link == "odv_j1_link")
    assert (wheel.kind, wheel.size) == ("cylinder", (0.06, 0.04))


def test_a_missing_mesh_is_skipped(tmp_path: object) -> None:
    from pathlib import Path

    urdf = Path(str(tmp_path)) / "r.urdf"
    urdf.write_text(
        '<robot name="r"><link name="a"><visual><geometry><mesh filename="x.stl"/></geometry>'
        '</visual><visual><origin xyz="1 2 3" rpy="0 0 1.5707963267948966"/><geometry>'
        '<sphere radius="0.5"/></geometry><material name="m"><color rgba="1 0 0 0.5"/>'
        "</material></visual></link></robot>"
    )
    (v,) = read_visuals(urdf)
    assert (v.link, v.index, v.kind, v.size, v.rgba) == ("a", 1, "sphere", (0.5,), (1, 0, 0, 0.5))
    assert v.origin[:3, 3] == pytest.approx((1, 2, 3))
    assert v.origin[:3, :3] @ np.array([1.0, 0, 0]) == pytest.approx((0, 1, 0))


@pytest.mark.parametrize(
    "rpy",
    [
        (0.0, 0.0, 0.0),
        (0.3, -1.2, 2.5),
        (math.pi, 0.0, 0.0),
        (0.0, math.pi / 2, 0.0),
        (3.0, 0.1, -3.0),
    ],
)
def test_quaternions_round_trip(rpy: tuple[float, float, float]) -> None:
    R = rpy_matrix(rpy)
    q = matrix_to_wxyz(R)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert q[0] >= 0.0
    assert wxyz_to_matrix(q) == pytest.approx(R, abs=1e-12)


def test_link_poses_agree_with_the_cores_kinematics() -> None:
    """The hand links of the full URDF (viewer) are the hand frames of the core's kinematics."""
    q = comfortable_pose(ROBOT)
    q[ROBOT.index("vehicle_x")] = 250.0  # mm
    q[ROBOT.index("vehicle_theta")] = 30.0  # deg
    q[ROBOT.index("waist_ry")] = 12.0
    poser = RobotPoser(ROBOT)
    kin = Kinematics(ROBOT)
    kin.update(q * ROBOT.to_si)
    for link in ("r_hand_link", "l_hand_link"):
        assert link not in poser.links  # no visual: ask the model directly
    poses = dict(zip(poser.links, poser.link_poses(q), strict=True))
    # the wrist sphere sits at the wrist centre W of the core's kinematics
    for a, link in enumerate(("r_arm_j6_link", "l_arm_j6_link")):
        assert poses[link][:3, 3] == pytest.approx(kin.points[a][2], abs=1e-9)
    for a, link in enumerate(("r_arm_j4_link", "l_arm_j4_link")):
        assert poses[link][:3, 3] == pytest.approx(kin.points[a][1], abs=1e-9)
    base = poses["base_link"]
    assert base == pytest.approx(planar_transform(0.25, 0.0, math.radians(30.0)), abs=1e-12)


def test_real_model_values_move_wheels_and_grippers() -> None:
    poser = RobotPoser(ROBOT)
    q = comfortable_pose(ROBOT)
    before = dict(zip(poser.links, poser.link_poses(q), strict=True))
    real = np.zeros(ROBOT.n_real)
    real[ROBOT.real_index("odv_j1")] = 1.0
    real[ROBOT.real_index("gripper")] = -0.5
    after = dict(zip(poser.links, poser.link_poses(q, real), strict=True))
    for link in ("odv_j1_link", "r_gripper_thumb_link", "l_gripper_thumb_link"):
        assert not np.allclose(before[link][:3, :3], after[link][:3, :3])
    assert after["r_arm_j6_link"] == pytest.approx(before["r_arm_j6_link"])  # arms: virtual


@pytest.mark.parametrize("name", ["tiago_dual", "pr2", "tiago_pro"])
def test_the_meshes_of_a_shipped_robot_are_read(name: str) -> None:
    """Every mesh visual of the URDF resolves (``package://``) and loads with triangles of a
    plausible size (metres)."""
    from redundancy.model import load_robot
    from redundancy.model.meshes import load_mesh

    robot = load_robot(name)
    visuals = read_visuals(robot.urdf_path)
    meshes = [v for v in visuals if v.kind == "mesh"]
    text = re.sub(r"<!--.*?-->", "", Path(robot.urdf_path).read_text(), flags=re.S)
    assert len(meshes) >= 15 and len(meshes) == text.count("<mesh") - _in_collisions(text)
    for v in meshes:
        assert v.mesh is not None
        mesh = load_mesh(v.mesh, (v.size[0], v.size[1], v.size[2]))
        assert len(mesh.faces) > 0 and mesh.faces.max() < len(mesh.vertices)
        assert 0.005 < float(np.ptp(mesh.vertices, axis=0).max()) < 1.5, v.mesh


def test_collada_and_bad_mesh_files(tmp_path: Path) -> None:
    """A COLLADA mesh of TIAGo++ (its collision geometry) reads through pycollada; a missing or
    broken file is a MeshError naming it."""
    from redundancy.model import load_robot
    from redundancy.model.meshes import MeshError, load_mesh, mesh_path

    robot = load_robot("tiago_dual")
    (dae,) = set(
        re.findall(r'filename="([^"]*arm_4_collision\.dae)"', Path(robot.urdf_path).read_text())
    )
    mesh = load_mesh(mesh_path(dae, robot.urdf_path))
    assert len(mesh.faces) > 10 and 0.05 < float(np.ptp(mesh.vertices, axis=0).max()) < 0.5
    with pytest.raises(MeshError, match=r"nothing\.stl"):
        mesh_path("nothing.stl", robot.urdf_path)
    with pytest.raises(MeshError, match="not installed"):
        mesh_path("package://no-such-package/x.stl", robot.urdf_path)
    broken = tmp_path / "broken.stl"
    broken.write_bytes(b"solid x\nfacet nonsense\n")
    with pytest.raises(MeshError, match=r"broken\.stl"):
        load_mesh(mesh_path(str(broken), robot.urdf_path))


def _in_collisions(text: str) -> int:
    return sum(
        block.count("<mesh") for block in re.findall(r"<collision.*?</collision>", text, re.S)
    )


@pytest.mark.parametrize("name", ["tiago_dual", "pr2"])
def test_an_added_base_places_the_whole_model(name: str) -> None:
    """On a robot whose base axes the robot file adds, the viewer's links follow x, y, θ: the
    hands of the full URDF are the core's control points wherever the base is."""
    from redundancy.model import load_robot

    robot = load_robot(name)
    poser = RobotPoser(robot)
    kin = Kinematics(robot)
    q = robot.home_port()
    q[robot.index("base_x")], q[robot.index("base_y")] = 250.0, -100.0  # mm
    q[robot.index("base_theta")] = 30.0  # deg
    kin.update(q * robot.to_si)
    hands = tuple(arm.hand for arm in robot.arms.values())
    for a, pose in enumerate(poser.frame_poses(hands, q)):
        assert pose == pytest.approx(kin.control_point[a], abs=1e-9)
    with pytest.raises(ValueError, match="no frame"):
        poser.frame_poses(("nowhere",), q)
