"""The viewer on robots other than SmartPal5, in a real browser (Debian's chromium through
Playwright): TIAGo++ with its URDF meshes (STL, placed on the base the robot file adds), the core
alone in closed loop (``redundancy view --robot tiago_dual --core-only``). The panel's redundant
axes are TIAGo++'s, the robot's meshes cover the page, the closest pair is shown and the panel's
"Collision shapes" box draws the self-collision shapes."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from redundancy.apps.viewer import CoreOnlySession, Viewer
from redundancy.model import load_robot
from tests.waiting import wait_until

from .browser import (
    PAGE_JS,
    WIDTH,
    image,
    open_browser,
    open_page,
    readout,
    requires_chromium,
)

ARTIFACT = Path(__file__).resolve().parents[2] / "runs" / "test-artifacts" / "viewer-tiago_dual.png"

pytestmark = requires_chromium


@pytest.fixture(scope="module")
def viewer() -> Iterator[Viewer]:
    session = CoreOnlySession(robot=load_robot("tiago_dual"), playing=True)
    v = Viewer(session, port=0).start()
    yield v
    v.close()


@pytest.fixture(scope="module")
def page(viewer: Viewer) -> Iterator[Any]:
    for browser in open_browser():
        page = open_page(browser, viewer.url)
        wait_until(lambda: len(viewer.server.get_clients()) == 1, what="the page to connect")
        yield page
        page.close()


def test_tiago_dual_is_drawn_with_its_meshes_and_its_axes(viewer: Viewer, page: Any) -> None:
    assert "TIAGo" in viewer.session.title
    found = page.evaluate(PAGE_JS)
    for label in ("Torso lift", "Base x", "Base θ", "Right elbow", "Left elbow"):
        assert found["labels"].count(label) == 1, (label, found["labels"])
    for smartpal in ("Waist ry", "Vehicle x"):
        assert smartpal not in found["labels"]
    wait_until(lambda: readout(page, "Converged") in ("yes", "no"), what="status_out")
    scene = viewer.scene
    meshes = [v for v in scene.poser.visuals if v.kind == "mesh"]
    assert len(meshes) >= 15
    assert {"arm_right_4_link", "arm_left_4_link", "torso_lift_link", "base_link"} <= set(
        scene.links
    )
    with_robot = image(page.screenshot())
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACT))
    scene.root.visible = False
    # until the page has drawn the change (no fixed delay: CI's machine is busy)
    wait_until(
        lambda: _changed(page, with_robot) > 5_000,
        what="the robot's meshes to cover more than 5,000 pixels",
    )
    scene.root.visible = True
    # the closest pair is drawn; ticking "Collision shapes" shows the robot file's shapes
    assert scene.closest is not None and scene.closest_segment.visible
    assert readout(page, "Closest pair").endswith("mm")
    page.get_by_label("Collision shapes", exact=True).check()
    wait_until(lambda: scene.collision_root.visible, what="the shapes to be shown")
    wait_until(
        lambda: _changed(page, with_robot) > 2_000,
        what="the collision shapes to cover more than 2,000 pixels",
    )


def _changed(page: Any, before: Any) -> int:
    """Pixels of the 3-D view (the panel left out) that differ from ``before``."""
    changed = np.any(np.abs(image(page.screenshot()) - before) > 30.0, axis=-1)
    changed[:, int(WIDTH * 0.68) :] = False
    return int(changed.sum())
