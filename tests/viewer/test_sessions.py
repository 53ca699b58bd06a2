"""Viewer sessions without a browser: the teleoperation override, the core-only loop, the
in-process sample system (splice, scenario hold, hand-back) and replays of MCAP logs."""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from redundancy.apps.viewer import (
    CoreOnlySession,
    ReplayError,
    ReplaySession,
    SampleSystemSession,
)
from redundancy.apps.viewer.session import TargetOverride, blend_hand_poses
from redundancy.components.ports import port_catalog
from redundancy.components.quintic import quintic_blend as quintic
from redundancy.core.types import Mode, RedundantAxesMask, RightLeft
from redundancy.model import load_robot
from redundancy.model.ports import poses_from_port

FloatArray = npt.NDArray[np.float64]
ROBOT = load_robot()
LAYOUT = port_catalog(ROBOT).layout("RedundancySolutionCore", "xyzR_in")


def _shifted(values: FloatArray, arm: int, dx_m: float) -> FloatArray:
    pose = poses_from_port(LAYOUT, values)[arm].copy()
    pose[0, 3] += dx_m
    return pose


# ------------------------------------------------------------------------- the override
def _linear(a: FloatArray, b: FloatArray, s: float) -> FloatArray:
    return a + s * (b - a)


def test_the_override_passes_through_takes_over_and_hands_back_smoothly() -> None:
    o = TargetOverride(_linear, handback_s=1.0)
    up = np.array([0.0, 0.0])
    assert o.output(None, 0.0) is None
    assert o.output(up, 0.0) is up
    o.start(None)  # from the last output
    o.set(np.array([5.0, 5.0]))
    assert o.output(np.array([1.0, 1.0]), 0.1) == pytest.approx([5.0, 5.0])
    o.stop(1.0)
    outputs = [o.output(np.array([1.0, 1.0]), 1.0 + k * 0.01) for k in range(0, 120)]
    values = np.array([v[0] for v in outputs if v is not None])
    assert values[0] == pytest.approx(5.0)  # no jump at release
    assert values[-1] == pytest.approx(1.0)  # the scenario's value after the hand-back
    assert np.max(np.abs(np.diff(values))) < 4.0 * 1.875 * 0.01 + 1e-9  # quintic: peak 1.875/s
    assert quintic(0.5) == pytest.approx(0.5)


def test_hand_poses_blend_along_the_geodesic() -> None:
    a = np.zeros(len(LAYOUT))
    for rows in LAYOUT.rotation_index:
        a[rows] = np.eye(3).reshape(9)
    b = a.copy()
    c, s = math.cos(1.0), math.sin(1.0)
    b[LAYOUT.rotation_index[0]] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).reshape(9)
    b[LAYOUT.position_index[0]] = (100.0, 0.0, 0.0)
    mid = blend_hand_poses(LAYOUT, a, b, 0.5)
    R = mid[LAYOUT.rotation_index[0]].reshape(3, 3)
    assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(0.5)
    assert mid[LAYOUT.position_index[0]] == pytest.approx((50.0, 0.0, 0.0))


# ------------------------------------------------------------------------- core only
def test_core_only_follows_its_motion_and_the_operator() -> None:
    session = CoreOnlySession(playing=False)
    session.step(50)
    snap = session.snapshot()
    assert snap.xyzR_in is not None and snap.xyzR_out is not None and snap.status is not None
    assert snap.time_s == pytest.approx(0.5)
    reply = session.call("select_mode", int(Mode.CP), int(RightLeft.DUAL), False)
    assert reply.id == 0 and "CP" in reply.comment
    assert session.call("select_mode", 7, 2, False).id != 0  # the core's own rejection
    assert session.call("no_such_operation").id != 0
    assert session.call("select_redundancy", "not a mask").id != 0
    assert session.call("select_mode").id == -1  # a TypeError is a reply, never raised
    target = _shifted(snap.xyzR_in, 0, 0.03)
    session.set_hand_target(0, target)  # takes over the hands
    held = session.snapshot().scenario_s
    session.step(100)
    snap = session.snapshot()
    assert snap.teleoperating and snap.scenario_s == held  # the built-in motion is held
    assert snap.xyzR_in is not None and snap.xyzR_out is not None
    assert poses_from_port(LAYOUT, snap.xyzR_in)[0] == pytest.approx(target, abs=1e-9)
    assert np.linalg.norm(snap.xyzR_out[:3] - snap.xyzR_in[:3]) < 1.0  # mm: reached
    session.set_teleoperation(False)
    previous = snap.xyzR_in.copy()
    jumps = []
    for _ in range(150):
        session.step()
        x = session.snapshot().xyzR_in
        assert x is not None
        jumps.append(float(np.max(np.abs(x - previous))))
        previous = x
    assert max(jumps) < 1.0  # mm per cycle: blended back, no jump
    session.restart()
    assert session.snapshot().time_s == 0.0 and not session.snapshot().teleoperating


def test_core_only_redundant_override_drives_mode_1() -> None:
    session = CoreOnlySession(playing=False)
    assert session.call("select_mode", int(Mode.REDUNDANT), int(RightLeft.RIGHT), False).id == 0
    session.step(2)
    snap = session.snapshot()
    assert snap.redun_cur is not None
    goal = snap.redun_cur.copy()
    goal[ROBOT.redundant_index("right_elbow")] += 10.0
    session.set_redundant_targets(goal)
    session.step(300)
    snap = session.snapshot()
    assert snap.redundant_override and snap.redun_cur is not None
    assert snap.redun_cur[ROBOT.redundant_index("right_elbow")] == pytest.approx(
        goal[ROBOT.redundant_index("right_elbow")], abs=0.05
    )


# ------------------------------------------------------------------------- sample system
@pytest.fixture(scope="module")
def system() -> Iterator[SampleSystemSession]:
    session = SampleSystemSession("short", playing=False)
    yield session
    session.close()


def test_the_operator_is_spliced_between_trajectory_and_core(system: SampleSystemSession) -> None:
    names = [c.name for c in system.system.components]
    assert (
        names.index("TrajectoryCalculation")
        < names.index("Viewer")
        < names.index("RedundancySolutionCore")
    )
    core = system.system.component("RedundancySolutionCore")
    trajectory = system.system.component("TrajectoryCalculation")
    system.step(20)
    sent = trajectory.out_ports["xyzR_ref_out"].last
    received = core.in_ports["xyzR_in"].latest
    assert sent is not None and received is not None
    assert received.value.data == sent.value.data  # passed through unchanged, same cycle
    redun_sent = trajectory.out_ports["redun_ref_out"].last
    assert redun_sent is not None
    assert core.in_ports["redun_ref_in"].latest.value.data == redun_sent.value.data


def test_service_calls_reach_the_core(system: SampleSystemSession) -> None:
    mask = RedundantAxesMask(vehicle_x=False)
    reply = system.call("select_redundancy", mask)
    assert reply.id == 0
    assert system.core.redundancy == mask
    assert system.call("reset_original_frame").id == 0
    snap = system.snapshot()
    assert snap.core is not None and snap.core.redundancy == mask.by_axis()


def test_teleoperation_holds_the_scenario_and_hands_back(system: SampleSystemSession) -> None:
    system.step(150)  # into the second phase
    assert system.call("select_mode", int(Mode.CP), int(RightLeft.DUAL), False).id == 0
    snap = system.snapshot()
    assert snap.xyzR_in is not None
    system.set_teleoperation(True)
    scenario_s = snap.scenario_s
    target = _shifted(snap.xyzR_in, 1, -0.02)
    system.set_hand_target(1, target)
    system.step(80)
    snap = system.snapshot()
    assert snap.teleoperating and snap.scenario_s == scenario_s  # the planner's clock stands
    assert snap.xyzR_in is not None and snap.xyzR_out is not None
    assert poses_from_port(LAYOUT, snap.xyzR_in)[1] == pytest.approx(target, abs=1e-9)
    assert abs(snap.xyzR_out[12] - snap.xyzR_in[12]) < 1.0  # mm: the left hand followed
    system.set_teleoperation(False)
    previous = snap.xyzR_in
    worst = 0.0
    for _ in range(60):
        system.step()
        x = system.snapshot().xyzR_in
        assert x is not None
        worst = max(worst, float(np.max(np.abs(x - previous))))
        previous = x
    snap = system.snapshot()
    assert snap.scenario_s is not None and scenario_s is not None
    assert snap.scenario_s > scenario_s  # resumed
    assert worst < 2.0  # mm per cycle
    t, right, left = system.history()
    assert len(t) == len(right) == len(left) > 100


def test_restart_builds_the_system_anew(system: SampleSystemSession) -> None:
    system.restart()
    snap = system.snapshot()
    assert snap.time_s == 0.0 and snap.phase == "start-up"
    assert system.core.redundancy == RedundantAxesMask()


# ------------------------------------------------------------------------- replay
_HEADER = b"\x00\x01\x00\x00"


def _cdr(values: list[float]) -> bytes:
    """Float64MultiArray with an empty layout, as documented in report/mcap_log.py."""
    return struct.pack(f"<4sIII4x{len(values)}d", _HEADER, 0, 0, len(values), *values)


def write_log(path: Path, steps: int = 3) -> dict[str, list[list[float]]]:
    """A small log in the documented layout: four ports of the core and a phase event."""
    from mcap.writer import Writer

    n_q, n_redun = ROBOT.n_slots, ROBOT.n_redundant
    eye = list(np.eye(3).reshape(9))
    data: dict[str, list[list[float]]] = {"q": [], "x_in": [], "x_out": [], "r": []}
    for k in range(steps):
        q = [0.0] * n_q
        q[ROBOT.index("vehicle_x")] = 100.0 * k
        q[ROBOT.index("vehicle_theta")] = 90.0
        r = [0.0] * n_redun
        r[ROBOT.redundant_index("vehicle_x")] = 0.0  # O at the vehicle: reset at x = 100 k mm
        x_in = [400.0 + k, -200.0, 800.0, *eye, 400.0, 200.0, 800.0, *eye]
        x_out = [400.0, -200.0, 800.0, *eye, 400.0, 200.0, 800.0, *eye]
        for key, value in (("q", q), ("x_in", x_in), ("x_out", x_out), ("r", r)):
            data[key].append(value)
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start(library="test")
        writer.add_metadata("run", {"scenario": "/x/short.yaml", "control_period_s": "0.5"})
        schema = writer.register_schema("std_msgs/msg/Float64MultiArray", "ros2msg", b"")
        channels = {
            "q": writer.register_channel(
                "Ctrl/q_cur_out", "cdr", schema, {"readers": "RedundancySolutionCore.q_cur_in"}
            ),
            "x_in": writer.register_channel(
                "Traj/xyzR_ref_out", "cdr", schema, {"readers": "RedundancySolutionCore.xyzR_in"}
            ),
            "x_out": writer.register_channel("RedundancySolutionCore/xyzR_out", "cdr", schema),
            "r": writer.register_channel("RedundancySolutionCore/redun_cur_out", "cdr", schema),
        }
        events = writer.register_channel(
            "Planner/phase", "json", writer.register_schema("Planner/phase", "jsonschema", b"{}")
        )
        payload = {"index": 0, "name": "[1] CP DUAL", "mode": 0, "type": "DUAL"}
        writer.add_message(events, 500_000_000, json.dumps(payload).encode(), 500_000_000)
        for k in range(steps):
            t = k * 500_000_000
            for key, cid in channels.items():
                writer.add_message(cid, t, _cdr(data[key][k]), t)
        writer.finish()  # type: ignore[no-untyped-call]
    return data


def test_a_small_log_replays(tmp_path: Path) -> None:
    data = write_log(tmp_path / "log.mcap")
    session = ReplaySession(tmp_path, playing=False)  # the folder of a run
    assert session.duration_s == pytest.approx(1.0)
    assert session.period_s == 0.5 and "short" in session.title
    assert not session.can_command and session.call("select_mode", 0, 2, False).id != 0
    snap = session.snapshot()
    assert snap.q_cur is not None and snap.xyzR_in is not None and not snap.playing
    assert list(snap.q_cur) == data["q"][0] and snap.phase == "start-up"
    session.seek(0.7)
    snap = session.snapshot()
    assert snap.time_s == pytest.approx(0.7)
    assert snap.xyzR_in is not None and list(snap.xyzR_in) == data["x_in"][1]
    assert snap.phase == "[1] CP DUAL (mode 0, DUAL)"
    assert snap.frame_O == pytest.approx((0.1, 0.0, math.pi / 2))  # recovered from q and redun
    t, right, left = session.history()
    assert list(t) == pytest.approx([0.0, 0.5]) and list(right) == pytest.approx([0.0, 1.0])
    assert np.all(left == 0.0)
    session.seek(99.0)
    assert session.snapshot().finished
    session.play()  # at the end: plays from the start again
    assert session.snapshot().time_s < 0.5
    session.restart()
    session.close()


def test_a_bad_log_is_reported(tmp_path: Path) -> None:
    with pytest.raises(ReplayError, match="no such file"):
        ReplaySession(tmp_path)
    (tmp_path / "log.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(ReplayError, match="MCAP"):
        ReplaySession(tmp_path)


def test_the_log_of_redundancy_run_replays(tmp_path: Path) -> None:
    from redundancy.apps.session import RunOptions, run_scenario

    result = run_scenario(
        RunOptions("short", tmp_path, video=False, plots=False, progress=False), echo=print
    )
    assert (tmp_path / "log.mcap").is_file(), result.summary
    session = ReplaySession(tmp_path, playing=False)
    roles = session.recording.series
    assert {"q_cur", "q_real", "xyzR_in", "xyzR_out", "redun_ref", "redun_cur", "status"} <= set(
        roles
    )
    assert roles["xyzR_in"].topic == "TrajectoryCalculation/xyzR_ref_out"
    assert len(session.recording.phases) == 4
    session.seek(5.0)
    snap = session.snapshot()
    assert snap.phase.startswith("[1] CP DUAL")
    assert snap.q_real is not None and len(snap.q_real) == ROBOT.n_real
    assert snap.status is not None and snap.frame_O == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    t, right, _ = session.history()
    assert len(t) > 100 and np.nanmax(right) < 50.0


def test_the_sample_system_and_its_replay_on_another_robot(tmp_path: Path) -> None:
    """``redundancy view --robot pr2``: the sample system on PR2 (its generated scenario, its
    axes in the panel's state); and the log of ``redundancy run --robot pr2`` replays as PR2."""
    from redundancy.apps.session import RunOptions, run_scenario

    session = SampleSystemSession("short", playing=False, robot="pr2")
    try:
        assert session.robot.name == "PR2" and "PR2" in session.title
        assert session.core.robot.name == "PR2"
        session.step(120)
        snap = session.snapshot()
        assert snap.phase.startswith("[")  # a phase of the generated scenario is playing
        assert snap.core is not None and set(snap.core.redundancy) == set(
            session.robot.redundant_names
        )
        assert snap.q_cur is not None and len(snap.q_cur) == session.robot.n_slots
    finally:
        session.close()
    result = run_scenario(
        RunOptions("short", tmp_path, video=False, plots=False, progress=False, robot="pr2"),
        echo=lambda line: None,
    )
    assert result.status == 0, result.summary
    replay = ReplaySession(tmp_path, playing=False)
    assert replay.robot.name == "PR2" and "PR2" in replay.title
    replay.seek(1.0)
    snap = replay.snapshot()
    assert snap.q_cur is not None and len(snap.q_cur) == replay.robot.n_slots
