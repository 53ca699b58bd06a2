"""The MuJoCo model built from the URDF: structure, joint ranges, forward kinematics at q = 0."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="mujoco==4.0.1 is not installed (.venv/bin/pip install mujoco==4.0.1)"
)

from redundancy.sim import DEFAULT_URDF, Simulator, sim_joints  # noqa: E402
from redundancy.sim.mjcf import HEAD_CAMERA, TRACKING_CAMERA, build_model  # noqa: E402

JOINTS = sim_joints()
REAL_JOINTS = JOINTS.real
EXPECTED_REAL_ORDER = (
    ["waist_lower", "waist_upper"]
    + [f"right_j{i}" for i in range(1, 8)]
    + [f"left_j{i}" for i in range(1, 8)]
    + [f"odv_j{i}" for i in range(1, 5)]
    + ["gripper", "neck_j1", "neck_j2"]
)


def urdf_joints() -> dict[str, tuple[str, float | None, float | None]]:
    """URDF joint name -> (type, lower, upper), read straight from the file."""
    out: dict[str, tuple[str, float | None, float | None]] = {}
    for joint in ET.parse(DEFAULT_URDF).getroot().iter("joint"):
        limit = joint.find("limit")
        lower = upper = None
        if limit is not None and "lower" in limit.attrib:
            lower, upper = float(limit.attrib["lower"]), float(limit.attrib["upper"])
        out[joint.attrib["name"]] = (joint.attrib["type"], lower, upper)
    return out


def test_model_compiles_with_scene_and_servos() -> None:
    spec, model = build_model(DEFAULT_URDF, JOINTS, timestep=0.002)
    assert model.opt.timestep == 0.002
    assert np.allclose(model.opt.gravity, (0.0, 0.0, -9.81))
    assert model.nu == len(JOINTS.driven) == 24 + 3
    for name in (TRACKING_CAMERA, HEAD_CAMERA):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name) >= 0
    assert model.geom("floor").type == mujoco.mjtGeom.mjGEOM_PLANE
    assert model.nlight >= 1
    # no contact can disturb the dynamic mode
    assert np.all(model.geom_contype == 0) and np.all(model.geom_conaffinity == 0)
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    # the primitive visuals survived the URDF import, and fixed-joint frames are bodies
    assert model.ngeom > 20
    for body in ("l_gripper_link", "r_gripper_link", "l_hand_link", "camera_link"):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body) >= 0
    assert "<actuator>" in spec.to_xml()


def test_real_joint_table() -> None:
    assert [rj.name for rj in REAL_JOINTS] == EXPECTED_REAL_ORDER
    assert REAL_JOINTS[20].urdf_joints == ("r_gripper_thumb_joint", "l_gripper_thumb_joint")
    movable = {n for n, (kind, _, _) in urdf_joints().items() if kind != "fixed"}
    assert set(JOINTS.driven) == movable  # every URDF joint is driven, none twice
    assert len(JOINTS.driven) == len(movable)
    assert JOINTS.vehicle == ("vehicle_x_joint", "vehicle_y_joint", "vehicle_theta_joint")


def test_joint_ranges_equal_urdf_limits() -> None:
    _, model = build_model(DEFAULT_URDF, JOINTS)
    for name, (kind, lower, upper) in urdf_joints().items():
        if kind == "fixed":
            continue
        joint = model.joint(name)
        if kind == "continuous":
            assert not model.jnt_limited[joint.id], name
            continue
        assert model.jnt_limited[joint.id], name
        assert lower is not None and upper is not None
        assert joint.range[0] == pytest.approx(lower, abs=1e-12), name
        assert joint.range[1] == pytest.approx(upper, abs=1e-12), name


def test_simulator_joint_limits_follow_the_table(high_gain: Simulator) -> None:
    lower, upper = high_gain.joint_limits
    limits = urdf_joints()
    for i, rj in enumerate(REAL_JOINTS):
        kind, lo, hi = limits[rj.urdf_joints[0]]
        if kind == "continuous":
            assert lower[i] == -math.inf and upper[i] == math.inf
        else:
            assert (lower[i], upper[i]) == (lo, hi)


@pytest.mark.parametrize(
    ("body", "position", "axes"),
    [
        # fact sheet §1.2/§1.3/§1.1 (positions) and §2.4 (columns: x, y, z axes in the world)
        ("l_gripper_link", (-0.025, 0.200, 0.5405), ((0, -1, 0), (0, 0, -1), (1, 0, 0))),
        ("r_gripper_link", (-0.025, -0.200, 0.5405), ((0, 0, -1), (0, 1, 0), (1, 0, 0))),
        ("camera_link", (0.02, 0.0, 1.3465), ((1, 0, 0), (0, 1, 0), (0, 0, 1))),
    ],
)
def test_forward_kinematics_at_zero_matches_fact_sheet(
    high_gain: Simulator,
    body: str,
    position: tuple[float, float, float],
    axes: tuple[tuple[int, int, int], ...],
) -> None:
    pos, rot = high_gain.body_pose(body)
    np.testing.assert_allclose(pos, position, atol=1e-9)
    np.testing.assert_allclose(rot, np.array(axes, dtype=float).T, atol=1e-9)


def test_hand_frames_follow_project_rule(high_gain: Simulator) -> None:
    """Part B: at q = 0 the hand frame has x forward, z down the hand, y = z × x (both arms)."""
    for side in "lr":
        pos, rot = high_gain.body_pose(f"{side}_hand_link")
        np.testing.assert_allclose(rot, np.diag([1.0, -1.0, -1.0]), atol=1e-9)
        np.testing.assert_allclose(pos[2], 0.5405, atol=1e-9)
