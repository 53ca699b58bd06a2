"""``redundancy view --distributed``: the viewer attached to the sample system running in five
``redundancy component`` processes over DDS (scenario ``short``, launched once for the module
on a namespace of its own): the robot's state and the core's status reach the session, the
panel's service calls change the remote core, teleoperation and the run controls are off,
the page shows the panel, and a process that stops is reported."""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from redundancy.apps import distributed
from redundancy.apps.session import SYSTEM_FILE
from redundancy.apps.session.prepare import initial_state
from redundancy.apps.viewer import RemoteSystemSession, Viewer
from redundancy.apps.viewer.remote import TELEOPERATION_NOTE, find_topics
from redundancy.components.controller import SmartPalController
from redundancy.components.scenario import load_scenario
from redundancy.core.types import Mode, RightLeft
from redundancy.model import load_robot
from redundancy.rtc import read_system_file
from tests.waiting import wait_until

from ..dds.helpers import LOADED_S
from .browser import PAGE_JS, open_browser, open_page, readout, requires_chromium

DOMAIN = 150 + (os.getpid() + 40) % 80
"""A DDS domain of this test session (not ROS 2's default 0)."""
_names = itertools.count()
ROBOT = load_robot()
COMPONENTS = [spec.name for spec in read_system_file(SYSTEM_FILE).components]


CLICK_JS = """(name) => {
  const button = [...document.querySelectorAll("button")].find(
    (b) => b.textContent.trim() === name);
  button.click();
}"""


def _namespace() -> str:
    return f"view_{os.getpid()}_{next(_names)}"


def _params() -> dict[str, dict[str, Any]]:
    """What ``redundancy run --distributed`` sets: the scenario and its initial configuration."""
    q_real, pose = initial_state(
        load_scenario("short"), ROBOT, SmartPalController.gripper_deg.default
    )
    return {
        "Planner": {"scenario": "short"},
        "Simulator": {"initial_q": q_real, "initial_vehicle_pose": list(pose)},
        "SmartPalController": {"initial_vehicle_pose": list(pose)},
    }


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Viewer, dict[str, Any]]]:
    """The viewer (serving on a free loopback port) attached before the launch, and the
    processes."""
    namespace = _namespace()
    # calls wait as long as a loaded machine needs (the default 1 s once ran out at load 14)
    session = RemoteSystemSession(
        namespace, scenario="short", domain_id=DOMAIN, service_timeout_s=LOADED_S
    )
    viewer = Viewer(session, port=0).start()
    processes: dict[str, Any] = {}
    try:
        processes.update(
            distributed.launch(
                SYSTEM_FILE,
                namespace,
                domain_id=DOMAIN,
                params=_params(),
                setup=dict.fromkeys(COMPONENTS, distributed.WARM_UP),
                log_dir=tmp_path_factory.mktemp("view-distributed") / "logs",
            )
        )
        yield viewer, processes
    finally:
        distributed.shutdown(processes)
        viewer.close()


def readout_of(handle: Any) -> str:
    return str(handle.value)


def assign(handle: Any, value: object) -> None:
    handle.value = value


def remote(viewer: Viewer) -> RemoteSystemSession:
    session = viewer.session
    assert isinstance(session, RemoteSystemSession)
    return session


def test_the_topics_come_from_the_system_file() -> None:
    topics = find_topics(read_system_file(SYSTEM_FILE))
    assert (topics.core, topics.service, topics.state) == (
        "RedundancySolutionCore",
        "toRedundancy",
        "RedundancySolutionCore.state_out",
    )
    assert (topics.virtual, topics.real, topics.vehicle, topics.phase) == (
        "SmartPalController.q_cur_out",
        "Simulator.q_cur_out",
        "Simulator.vehicle_out",
        "Planner.phase_out",
    )


def test_the_session_receives_the_robot_state_and_the_cores_status(
    system: tuple[Viewer, dict[str, Any]],
) -> None:
    viewer, _ = system
    session = remote(viewer)
    assert (session.kind, session.can_command) == ("distributed", True)
    assert not session.can_teleoperate and not session.can_control_run

    def moving() -> bool:
        snap = session.snapshot()
        started = snap.playing and snap.q_cur is not None and snap.phase.startswith("[")
        return started and len(session.history()[0]) > 50  # half a second of cycles

    wait_until(moving, timeout=60.0, what="state_out, the simulator and a phase of the scenario")
    snap = session.snapshot()
    assert snap.q_cur is not None and snap.q_cur.shape == (ROBOT.n_slots,)
    assert snap.q_real is not None and snap.q_real.shape == (ROBOT.n_real,)
    for values, n in ((snap.xyzR_in, 24), (snap.xyzR_out, 24), (snap.redun_cur, 8)):
        assert values is not None and values.shape == (n,)
    assert snap.status is not None and snap.status.shape == (2,)
    assert 0.0 < snap.status[1] <= 1.0 and snap.status[0] in (0.0, 1.0)
    assert snap.core is not None and snap.core.mode in (0, 1, 2)
    assert snap.phase.split(" · ")[0] in {p.name for p in load_scenario("short").phases}
    # nothing wrong (an input of the core may be late for a cycle on a loaded machine)
    assert not [p for p in snap.problems if "stale inputs" not in p], snap.problems
    waist_ry = ROBOT.index("waist_ry")
    assert abs(snap.q_cur[waist_ry] - 10.0) < 5.0  # the scenario starts at 10°, moves ±3°
    t, right, left = session.history()
    assert len(t) > 50 and np.all(np.diff(t) > 0)
    assert np.isfinite(right[-20:]).all() and np.isfinite(left[-20:]).all()  # NaN: no target yet
    assert float(np.nanmax(right)) < 100.0  # mm
    viewer.refresh()
    assert readout_of(viewer.panel.converged) in ("yes", "no")
    assert "mode" in readout_of(viewer.panel.core_state)


def test_the_panels_service_calls_change_the_remote_core(
    system: tuple[Viewer, dict[str, Any]],
) -> None:
    viewer, _ = system
    session, panel = remote(viewer), viewer.panel
    # after the scenario, so that no phase of the planner calls in between
    wait_until(lambda: session.snapshot().finished, timeout=60.0, what="the end of the scenario")
    # the robot at rest: the drawn configuration (the simulator's q_cur_out and vehicle_out
    # through the controller's map) is the one the core measures (the controller's q_cur_out)
    with session._lock:
        drawn, measured = session.snapshot().q_cur, session._virtual
    assert drawn is not None and measured is not None
    assert np.abs(drawn - measured).max() < 0.05  # mm, deg
    assign(panel.mode, "0 CP")
    assign(panel.type, "RIGHT")
    assign(panel.hold, True)
    panel._select_mode()
    assert readout_of(panel.reply) == (
        "select_mode: 0 OK — mode CP, type RIGHT (HOLD of the other arm)"
    )

    def right_held() -> bool:
        core = session.snapshot().core
        return core is not None and (core.mode, core.type, core.hold_other_arm) == (
            Mode.CP,
            RightLeft.RIGHT,
            True,
        )

    wait_until(right_held, timeout=LOADED_S, what="state_out to show the new mode")
    viewer.refresh()
    assert "CP, RIGHT, HOLD" in readout_of(panel.core_state)
    # the mask is on no topic: the session keeps the accepted call's
    assign(panel.mask["vehicle_x"], False)
    panel._select_redundancy()
    assert readout_of(panel.reply).startswith("select_redundancy: 0 OK")
    core = session.snapshot().core
    assert core is not None and core.redundancy["vehicle_x"] is False
    # the remote core checks the limits
    assign(panel.lower["right_elbow"], 10.0)
    assign(panel.upper["right_elbow"], 0.0)
    panel._set_limits()
    assert readout_of(panel.reply).startswith("set_redundant_axes_limit: 5 REJECTED")
    core = session.snapshot().core
    assert core is not None and core.limits["right_elbow"].upper == pytest.approx(180.0)
    # O := the vehicle frame now (the robot at rest), as state_out shows
    vehicle = [ROBOT.index(n) for n in ("vehicle_x", "vehicle_y", "vehicle_theta")]
    before = session.snapshot()
    assert before.q_cur is not None
    vx, vy, vt = before.q_cur[vehicle]
    panel._reset_frame()
    assert readout_of(panel.reply).startswith("reset_original_frame: 0 OK")

    def frame_at_the_vehicle() -> bool:
        x, y, theta = session.snapshot().frame_O
        return math.hypot(x * 1e3 - vx, y * 1e3 - vy) < 1.0 and abs(math.degrees(theta) - vt) < 0.05

    wait_until(frame_at_the_vehicle, timeout=LOADED_S, what="O at the vehicle")
    assign(panel.type, "DUAL")
    assign(panel.hold, False)
    panel._select_mode()
    assert readout_of(panel.reply).startswith("select_mode: 0 OK")


def test_teleoperation_and_the_run_controls_are_off(system: tuple[Viewer, dict[str, Any]]) -> None:
    viewer, _ = system
    panel, session = viewer.panel, remote(viewer)
    assert panel.teleop.disabled and panel.override.disabled and panel.snap_targets.disabled
    assert all(slider.disabled for slider in panel.sliders)
    assert not any(gizmo.visible for gizmo in panel.gizmos.values())
    assert panel.play.disabled and panel.pause.disabled and panel.restart.disabled
    assert panel.teleop_note is not None and panel.run_note is not None
    assert not panel.select_mode.disabled and not panel.reset_frame.disabled
    session.set_teleoperation(True)
    session.set_hand_target(0, np.eye(4))
    snap = session.snapshot()
    assert not snap.teleoperating and not snap.redundant_override


@requires_chromium
def test_the_page_shows_the_distributed_system(system: tuple[Viewer, dict[str, Any]]) -> None:
    viewer, _ = system
    with contextlib.contextmanager(open_browser)() as context:
        page = open_page(context, viewer.url)
        found = page.evaluate(PAGE_JS)
        for name in ("Select mode", "Select redundancy", "Set limits", "Reset original frame"):
            assert name in found["buttons"], name
        assert "teleoperation and the redundant-axis sliders are off" in found["text"]
        assert TELEOPERATION_NOTE.split(":")[0] in found["text"]
        wait_until(lambda: readout(page, "Converged") in ("yes", "no"), what="status_out")
        wait_until(lambda: "mode" in readout(page, "Core state"), what="the core's state")
        assign(viewer.panel.reply, "")
        wait_until(lambda: readout(page, "Reply") == "", what="the reply cleared")
        # one script (Playwright's actionability checks wait on the page's busy main thread)
        page.evaluate(CLICK_JS, "Select mode")
        wait_until(lambda: readout(page, "Reply").startswith("select_mode: 0 OK"), what="reply")
        page.close()


def test_a_process_that_stops_is_reported(system: tuple[Viewer, dict[str, Any]]) -> None:
    """(Last: it stops the system.)"""
    viewer, processes = system
    session = remote(viewer)
    codes = distributed.shutdown(processes)
    assert set(codes.values()) == {0}, codes
    wait_until(
        lambda: "RedundancySolutionCore: its process left" in session.snapshot().problems,
        timeout=LOADED_S,
        what="the core's process to be reported gone",
    )
    wait_until(lambda: not session.snapshot().playing, timeout=LOADED_S, what="state_out to age")
    reply = session.call("reset_original_frame")
    assert reply.id == -1 and "ServiceUnavailable" in reply.comment


def test_without_a_system_the_session_waits_and_calls_fail_cleanly() -> None:
    session = RemoteSystemSession(
        _namespace(), scenario=None, domain_id=DOMAIN, service_timeout_s=0.2
    )
    try:
        session.start()
        snap = session.snapshot()
        assert snap.q_cur is None and snap.core is None and not snap.playing
        assert any(p.startswith("waiting for RedundancySolutionCore") for p in snap.problems)
        started = time.monotonic()
        reply = session.call("select_mode", 0, 2, False)
        assert reply.id == -1 and "ServiceUnavailable" in reply.comment
        assert time.monotonic() - started < LOADED_S  # the time-out (0.2 s), not a hang
        assert session.call("no_such_operation").id != 0
    finally:
        session.close()


def test_a_bad_system_file_is_refused(tmp_path: Path) -> None:
    from redundancy.apps.viewer import RemoteError

    path = tmp_path / "empty.yaml"
    path.write_text("name: empty\ncomponents: []\n", encoding="utf-8")
    with pytest.raises(RemoteError, match="no RedundancySolutionCore"):
        RemoteSystemSession("x", system_file=path, domain_id=DOMAIN)
