"""The self-collision view: the shapes of the robot file posed where the core's collision
kinematics has them, and the closest pair the core reports, on more than one robot."""

from __future__ import annotations

import numpy as np
import pytest

from redundancy.apps.viewer import CoreOnlySession, Viewer
from redundancy.apps.viewer.scene import capsule_mesh
from redundancy.model import load_robot


@pytest.mark.parametrize("name", ["smartpal5", "tiago_dual"])
def test_the_closest_pair_is_the_cores(name: str) -> None:
    session = CoreOnlySession(robot=load_robot(name), playing=False)
    viewer = Viewer(session, port=0)
    try:
        for _ in range(3):
            session.step(40)  # the built-in motion moves the hands
            viewer.refresh()
            out = session._last
            scene = viewer.scene
            assert scene.closest is not None and out.closest_pair is not None
            link_a, link_b, mm = scene.closest
            assert (link_a, link_b) == out.closest_pair
            assert mm == pytest.approx(out.min_distance_mm, abs=1e-6)
            assert scene.closest_segment.visible and scene.closest_label.visible
            assert f"{mm:.1f} mm" in viewer.panel.closest.value
        shapes = session.robot.collision.shapes
        assert len(scene.collision_frames) == len(shapes)
        assert not scene.collision_root.visible  # hidden until asked for
        viewer.panel.show_shapes.value = True
        scene.show_collision(viewer.panel.show_shapes.value)
        assert scene.collision_root.visible
        # a shape's frame is its pose in the world: the collision kinematics' own
        col = scene.collision
        assert col is not None
        for frame, T in zip(scene.collision_frames, col.world, strict=True):
            assert np.allclose(frame.position, T[:3, 3])
    finally:
        viewer.close()


def test_a_capsule_mesh_is_the_capsule() -> None:
    vertices, faces = capsule_mesh(0.1, 0.05)
    assert vertices.min(axis=0) == pytest.approx((-0.05, -0.05, -0.15), abs=1e-6)
    assert vertices.max(axis=0) == pytest.approx((0.05, 0.05, 0.15), abs=1e-6)
    axis = np.linalg.norm(vertices[:, :2], axis=1)
    assert axis.max() == pytest.approx(0.05, abs=1e-6) and faces.max() < len(vertices)
