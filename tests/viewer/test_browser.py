"""The viewer in a real browser: Debian's chromium driven by Playwright (never
``playwright install``: ``.ci/run`` installs ``/usr/bin/chromium``).

One viewer of the in-process sample system (scenario ``short``) on a free loopback port and
one page for the whole module: the robot and the panel are there, the mode changes through
the panel, a real mouse drag of the right hand's gizmo (its x arrow, found by projecting it
with the browser's camera) changes the core's ``xyzR_in``, a screenshot is saved
(``runs/test-artifacts/viewer.png``), and the server binds 127.0.0.1 only."""

from __future__ import annotations

import contextlib
import math
import shutil
import socket
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from redundancy.apps.viewer import SampleSystemSession, Viewer
from redundancy.apps.viewer.geometry import wxyz_to_matrix
from redundancy.core.types import Mode, RightLeft
from tests.waiting import wait_until

from .browser import (
    PAGE_JS,
    WIDTH,
    FloatArray,
    image,
    open_browser,
    open_page,
    readout,
    requires_chromium,
)

ARTIFACT = Path(__file__).resolve().parents[2] / "runs" / "test-artifacts" / "viewer.png"

pytestmark = requires_chromium
REQUESTS: list[str] = []
"""Every request the page made."""


@pytest.fixture(scope="module")
def viewer() -> Iterator[Viewer]:
    v = Viewer(SampleSystemSession("short", playing=True), port=0).start()
    yield v
    v.close()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    yield from open_browser()


@pytest.fixture(scope="module")
def page(viewer: Viewer, browser: Any) -> Iterator[Any]:
    page = open_page(browser, viewer.url, REQUESTS)
    wait_until(lambda: len(viewer.server.get_clients()) == 1, what="the page to connect")
    yield page
    page.close()


def core_of(viewer: Viewer) -> Any:
    session = viewer.session
    assert isinstance(session, SampleSystemSession)
    return session.core


def test_the_page_shows_the_robot_and_the_panel(viewer: Viewer, page: Any) -> None:
    found = page.evaluate(PAGE_JS)
    for name in (
        "Play",
        "Pause",
        "Restart",
        "Select mode",
        "Select redundancy",
        "Set limits",
        "Model limits",
        "Set offset",
        "Reset original frame",
        "Targets to current",
    ):
        assert found["buttons"].count(name) == 1, name
    for label in (
        "Mode",
        "Type",
        "HOLD other arm",
        "Right elbow",
        "Left elbow",
        "Waist rx",
        "Waist ry",
        "Waist rz",
        "Vehicle x",
        "Vehicle y",
        "Vehicle θ",
        "Teleoperate hands",
        "Override redundant axes",
        "Right elbow target [deg]",
        "Vehicle x target [mm]",
        "Time",
        "Phase",
        "Converged",
        "Condition σmin/σmax",
        "Core state",
        "Problems",
        "Reply",
    ):
        assert found["labels"].count(label) == 1, label
    for text in (
        "selectMode",
        "selectRedundancy",
        "setRedundantAxesLimit",
        "setControlPointOffset",
        "resetOriginalFrame",
        "Teleoperation",
        "Tracking error [mm]",
    ):
        assert text in found["text"], text
    assert page.get_by_label("Mode", exact=True).count() == 1  # the inputs are tied to labels
    # the page loads nothing from anywhere but the viewer (no CDN, no fonts, no tunnel)
    origin = viewer.url.rstrip("/")
    assert REQUESTS and all(u.startswith((origin, "data:", "blob:")) for u in REQUESTS), REQUESTS
    # the scenario plays: a phase, status_out and the elbow angles reach the page
    wait_until(lambda: readout(page, "Phase").startswith("["), what="a phase of the scenario")
    wait_until(lambda: readout(page, "Converged") in ("yes", "no"), what="status_out")
    condition = float(readout(page, "Condition σmin/σmax"))
    assert 0.0 < condition <= 1.0
    # every URDF link with a visual is a scene node; the browser really draws the robot
    scene = viewer.scene
    assert set(scene.links) >= {
        "base_link",
        "lumbar_upper_link",
        "r_arm_j5_link",
        "l_gripper_link",
        "odv_j3_link",
        "camera_link",
    }
    with_robot = image(page.screenshot())
    scene.root.visible = False
    time.sleep(0.8)
    without_robot = image(page.screenshot())
    scene.root.visible = True
    changed = np.any(np.abs(with_robot - without_robot) > 30.0, axis=-1)
    changed[:, int(WIDTH * 0.68) :] = False  # ignore the panel
    assert changed.sum() > 5_000, "the robot covers too few pixels of the page"


def test_the_mode_changes_through_the_panel(viewer: Viewer, page: Any) -> None:
    page.get_by_role("button", name="Pause").click()
    wait_until(lambda: "(paused)" in readout(page, "Time"), what="the pause")
    core = core_of(viewer)
    page.get_by_label("Mode", exact=True).click()
    page.get_by_role("option", name="2 CP_AND_REDUNDANT").click()
    page.get_by_label("Type", exact=True).click()
    page.get_by_role("option", name="RIGHT", exact=True).click()
    page.get_by_role("button", name="Select mode").click()
    wait_until(lambda: core.mode == Mode.CP_AND_REDUNDANT, what="the core's mode")
    assert core.type == RightLeft.RIGHT
    wait_until(lambda: "OK" in readout(page, "Reply"), what="the reply")
    assert readout(page, "Reply").startswith("select_mode: 0 OK")
    wait_until(lambda: "CP_AND_REDUNDANT, RIGHT" in readout(page, "Core state"))
    # back to CP, both hands (for the drag below)
    page.get_by_label("Mode", exact=True).click()
    page.get_by_role("option", name="0 CP").click()
    page.get_by_label("Type", exact=True).click()
    page.get_by_role("option", name="DUAL", exact=True).click()
    page.get_by_role("button", name="Select mode").click()
    wait_until(lambda: core.mode == Mode.CP and core.type == RightLeft.DUAL)


def _project(camera: Any, point: FloatArray) -> tuple[float, float]:
    """Pixel of a world point on the page (three.js perspective camera, vertical fov)."""
    position = np.asarray(camera.position, dtype=np.float64)
    forward = np.asarray(camera.look_at, dtype=np.float64) - position
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(camera.up_direction, dtype=np.float64))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = point - position
    x, y, z = float(d @ right), float(d @ up), float(d @ forward)
    t = math.tan(camera.fov / 2.0)
    ndc_x, ndc_y = x / z / (t * camera.aspect), y / z / t
    return ((ndc_x + 1.0) / 2.0 * camera.image_width, (1.0 - ndc_y) / 2.0 * camera.image_height)


def test_dragging_a_hand_gizmo_moves_the_target_xyzr_in(viewer: Viewer, page: Any) -> None:
    """A real mouse drag in the page (headless WebGL: swiftshader) on the gizmo's x arrow."""
    session = viewer.session
    assert isinstance(session, SampleSystemSession)
    core_component = session.system.component("RedundancySolutionCore")
    before = np.array(core_component.xyzR_in.latest.value.data[:3])
    gizmo = viewer.panel.gizmos["right"]
    time.sleep(0.3)  # paused: the gizmo stands at the target
    start = gizmo.position.copy()
    R = wxyz_to_matrix(gizmo.wxyz)
    (client,) = viewer.server.get_clients().values()
    camera = client.camera
    x, y, theta = viewer.session.snapshot().frame_O  # the gizmo hangs below /O
    c, s = math.cos(theta), math.sin(theta)
    O_R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    to_world = lambda p: O_R @ p + np.array([x, y, 0.0])  # noqa: E731
    scale = gizmo.scale
    grab = _project(camera, to_world(start + R[:, 0] * 0.7 * scale))
    aim = _project(camera, to_world(start + R[:, 0] * 1.4 * scale))
    page.mouse.move(*grab)
    page.mouse.down()
    for k in range(1, 13):
        f = k / 12
        page.mouse.move(grab[0] + f * (aim[0] - grab[0]), grab[1] + f * (aim[1] - grab[1]))
        time.sleep(0.03)
    page.mouse.up()
    wait_until(lambda: np.linalg.norm(gizmo.position - start) > 0.03, what="the gizmo to move")
    moved = gizmo.position.copy()
    assert page.get_by_label("Teleoperate hands", exact=True).is_checked()  # grabbing took over
    page.get_by_role("button", name="Play").click()

    def target_followed() -> bool:
        now = np.array(core_component.xyzR_in.latest.value.data[:3])
        return bool(np.linalg.norm(now - moved * 1e3) < 1e-6)

    wait_until(target_followed, what="the core's xyzR_in to take the dragged pose")
    after = np.array(core_component.xyzR_in.latest.value.data[:3])
    assert np.linalg.norm(after - before) > 30.0  # mm
    wait_until(
        lambda: np.linalg.norm(np.array(core_component.xyzR_out.last.value.data[:3]) - after) < 2.0,
        what="the right hand to reach the dragged target",
    )


def test_a_screenshot_is_saved(viewer: Viewer, page: Any, tmp_path: Path) -> None:
    time.sleep(0.5)
    shot = tmp_path / "viewer.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 20_000
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(shot, ARTIFACT)


def _listening_addresses(port: int) -> list[str]:
    """Local addresses of the IPv4 sockets listening on ``port`` (Linux /proc/net/tcp)."""
    found = []
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, _, state = line.split()[1:4]
        address, hex_port = local.split(":")
        if state == "0A" and int(hex_port, 16) == port:
            found.append(socket.inet_ntoa(bytes.fromhex(address)[::-1]))
    return found


def test_the_server_binds_loopback_only(viewer: Viewer) -> None:
    port = viewer.port
    assert viewer.server.get_host() == "127.0.0.1"
    if Path("/proc/net/tcp").exists():
        assert _listening_addresses(port) == ["127.0.0.1"]
    with socket.create_connection(("127.0.0.1", port), timeout=2.0):
        pass
    others = ["127.0.0.2"]  # another loopback address of this machine
    with contextlib.suppress(OSError):
        others += [
            a for a in socket.gethostbyname_ex(socket.gethostname())[2] if not a.startswith("127.")
        ]
    for address in others:
        with pytest.raises(OSError):
            socket.create_connection((address, port), timeout=2.0).close()
