"""The distance kernel (closed forms against coal), its Jacobian rows (against finite
differences) and the collision geometry of every shipped robot (home collision-free;
SmartPal5's shapes those of the fact sheet and of its visual model)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import redundancy as rd
from redundancy.kinematics import Kinematics
from redundancy.kinematics.collision import CollisionKinematics
from redundancy.kinematics.distance import KIND_BOX, KIND_CAPSULE, pair_distance
from redundancy.model.collision import BOX, CAPSULE

coal = pytest.importorskip("coal")


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def _shape(rng: np.random.Generator, kind: int) -> tuple[np.ndarray, np.ndarray, object]:
    W = np.eye(4)
    W[:3, :3] = _rotation(rng)
    W[:3, 3] = rng.uniform(-0.3, 0.3, 3)
    if kind == KIND_CAPSULE:
        half, radius = rng.uniform(0.0, 0.2), rng.uniform(0.01, 0.08)
        if rng.random() < 0.2:
            half = 0.0
        g = coal.Capsule(radius, 2 * half) if half > 0 else coal.Sphere(radius)
        return W, np.array([half, radius, 0.0]), g
    h = rng.uniform(0.02, 0.2, 3)
    return W, h, coal.Box(*(2 * h))


@pytest.mark.parametrize(
    ("ka", "kb"),
    [
        (KIND_CAPSULE, KIND_CAPSULE),
        (KIND_CAPSULE, KIND_BOX),
        (KIND_BOX, KIND_CAPSULE),
        (KIND_BOX, KIND_BOX),
    ],
)
def test_distances_equal_coal(ka: int, kb: int) -> None:
    rng = np.random.default_rng(10 + 2 * ka + kb)
    scratch = np.empty(48)
    checked = 0
    for _ in range(1500):
        Wa, pa, ga = _shape(rng, ka)
        Wb, pb, gb = _shape(rng, kb)
        wa, wb, n = np.zeros(3), np.zeros(3), np.zeros(3)
        d = pair_distance(ka, Wa, pa, kb, Wb, pb, wa, wb, n, scratch)
        result = coal.DistanceResult()
        theirs = coal.distance(
            ga, coal.Transform3s(Wa[:3, :3], Wa[:3, 3]),
            gb, coal.Transform3s(Wb[:3, :3], Wb[:3, 3]),
            coal.DistanceRequest(), result,
        )  # fmt: skip
        if theirs <= 1e-6:
            assert d <= 1e-6, (d, theirs)  # both see the shapes touching or overlapping
            continue
        checked += 1
        assert abs(d - theirs) < 2e-6, (d, theirs)
        assert abs(np.linalg.norm(n) - 1.0) < 1e-9
        # the witnesses are the cores' closest points: along n, the distance plus the radii
        radii = (pa[1] if ka == KIND_CAPSULE else 0.0) + (pb[1] if kb == KIND_CAPSULE else 0.0)
        assert np.allclose(wb - wa, (d + radii) * n, atol=1e-9)
    assert checked > 500


@pytest.mark.parametrize("name", rd.shipped_robots())
def test_distance_rows_are_the_derivatives(name: str) -> None:
    robot = rd.load_robot(name)
    kin = Kinematics(robot)
    col = CollisionKinematics(robot, kin.pin, 0.3)
    rng = np.random.default_rng(3)
    home = robot.home_port() * robot.to_si
    active = np.array(robot.active)
    for _ in range(3):
        q = home.copy()
        q[active] += rng.uniform(-0.1, 0.1, active.size)
        kin.update(q)
        col.update_pinocchio(kin.data)
        m = col.n_rows
        assert m > 0
        rows, which = col.rows[:m].copy(), col.row_pair[:m].copy()
        eps = 1e-6
        fd = np.zeros_like(rows)
        for i, s in enumerate(active):
            values = []
            for sign in (1.0, -1.0):
                qq = q.copy()
                qq[s] += sign * eps
                kin.update(qq)
                col.update_pinocchio(kin.data)
                values.append(col.distance[which].copy())
            fd[:, i] = (values[0] - values[1]) / (2 * eps)
        separated = col.distance[which] > 1e-3
        assert np.abs(fd - rows)[separated].max() < 1e-6


@pytest.mark.parametrize("name", rd.shipped_robots())
def test_every_home_is_collision_free(name: str) -> None:
    robot = rd.load_robot(name)
    geometry = robot.collision
    assert len(geometry.shapes) >= 10 and len(geometry.pairs) >= 50
    arms = {robot.arms[a].hand for a in robot.arms}
    kin = Kinematics(robot)
    covered = {kin.model.frames[kin.model.getFrameId(s.link)].parentJoint for s in geometry.shapes}
    for arm in robot.arms.values():  # every moving arm body and the hand carry a shape
        hand_joint = kin.model.frames[kin.model.getFrameId(arm.hand)].parentJoint
        assert hand_joint in covered, arms
    col = CollisionKinematics(robot, kin.pin, 0.1)
    kin.update(robot.home_port() * robot.to_si)
    col.update_pinocchio(kin.data)
    assert col.min_distance >= rd.CoreConfig().collision_safe_distance, (
        col.min_distance,
        col.closest_pair,
    )


def test_smartpal5_shapes_follow_the_fact_sheet_and_the_visuals() -> None:
    robot = rd.load_robot("smartpal5")
    g = robot.collision

    def box(link: str) -> tuple[np.ndarray, np.ndarray]:
        (shape,) = g.shapes_of(link)
        assert shape.kind == BOX
        half = np.asarray(shape.half_extents)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        pts = (shape.local[:3, :3] @ (corners * half).T).T + shape.local[:3, 3]
        return pts.min(axis=0), pts.max(axis=0)

    lo, hi = box("base_link")  # the vehicle shell
    assert np.allclose(lo, (-0.376, -0.2775, 0.030), atol=1e-4)
    assert np.allclose(hi, (0.237, 0.2775, 0.545), atol=1e-4)
    lo, hi = box("lumbar_upper_link")  # torso: x forward, y down, z left
    assert np.allclose((lo[0], hi[0], lo[2], hi[2], lo[1]), (-0.125, 0.060, -0.124, 0.124, -0.6788))
    lo, hi = box("r_gripper_link")  # x down the hand, y toward the midline, z forward
    assert np.allclose(hi - lo, (0.1706, 0.087, 0.098))
    assert np.allclose((lo[0], hi[1], lo[1], lo[2], hi[2]), (0.0, 0.051, -0.036, -0.045, 0.053))
    # the visual model (URDF <visual>) is the collision model
    root = ET.parse(robot.urdf_path).getroot()
    for shape in g.shapes:
        link = next(e for e in root.findall("link") if e.get("name") == shape.link)
        tags = [v.find("geometry")[0] for v in link.findall("visual")]  # type: ignore[index]
        if shape.kind == BOX:
            size = 2 * np.asarray(shape.half_extents)
            assert any(
                t.tag == "box" and np.allclose([float(v) for v in t.get("size", "").split()], size)
                for t in tags
            ), shape.name
        else:
            assert shape.kind == CAPSULE
            assert any(
                t.tag in ("sphere", "cylinder")
                and abs(float(t.get("radius", "0")) - shape.radius) < 1e-9
                for t in tags
            ), shape.name


def test_pairs_leave_out_adjacent_and_disabled_links() -> None:
    g = rd.load_robot("smartpal5").collision
    pairs = set(g.link_pairs())
    for a, b in [
        ("lumbar_upper_link", "r_arm_j1_link"),  # adjacent: the shoulder on the torso
        ("r_arm_j1_link", "r_arm_j3_link"),  # adjacent through the shapeless j2 link
        ("r_arm_j3_link", "r_arm_j5_link"),  # disabled: they meet at the elbow
        ("base_link", "lumbar_upper_link"),  # disabled: cannot meet
    ]:
        assert (a, b) not in pairs and (b, a) not in pairs
    assert ("r_gripper_link", "l_gripper_link") in pairs
    assert ("base_link", "r_gripper_link") in pairs
    pr2 = rd.load_robot("pr2").collision.link_pairs()
    assert ("r_shoulder_pan_link", "r_shoulder_lift_link") not in pr2  # SRDF: adjacent


def test_collision_geometry_matches_pinocchio_coal_on_the_robot() -> None:
    """The kernel over SmartPal5's pairs against pin.computeDistances on the same shapes."""
    from benchmarks.collision_cycle import coal_model  # the benchmark's GeometryModel

    robot = rd.load_robot("smartpal5")
    kin = Kinematics(robot)
    col = CollisionKinematics(robot, kin.pin, 10.0)  # every pair exact
    geom, gdata = coal_model(robot, kin)
    rng = np.random.default_rng(5)
    home = robot.home_port() * robot.to_si
    for _ in range(5):
        q = home.copy()
        q[np.array(robot.active)] += rng.uniform(-0.3, 0.3, robot.n_active)
        kin.update(q)
        col.update_pinocchio(kin.data)
        pin.computeDistances(kin.model, kin.data, geom, gdata, kin.configuration(q))
        theirs = np.array([r.min_distance for r in gdata.distanceResults])
        apart = theirs > 1e-6
        assert np.abs(theirs[apart] - col.distance[apart]).max() < 2e-6
