"""The sample system end to end: its system file against spec §5.3, the short scenario through
``redundancy run`` (summary, log, plots), and a one-second video when OpenGL works."""

from __future__ import annotations

import json
import os
from pathlib import Path
from textwrap import dedent
from typing import Any

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco
pytest.importorskip("mujoco", reason="mujoco==4.0.1 is not installed")

import redundancy.components  # noqa: F401  (registers the component types)
from redundancy.apps import cli
from redundancy.apps.session import SYSTEM_FILE, RunOptions, run_scenario
from redundancy.rtc import load_system, read_system_file

# spec §5.3 (the connection table of RT System Editor), then the simulator's links
SPEC_CONNECTIONS = {
    ("SmartPalController.q_cur_out", "RedundancySolutionCore.q_cur_in"),
    ("RedundancySolutionCore.q_ref_out", "SmartPalController.q_arm_ref_in"),
    ("RedundancySolutionCore.xyzR_out", "TrajectoryCalculation.xyzR_cur_in"),
    ("RedundancySolutionCore.redun_cur_out", "TrajectoryCalculation.redun_cur_in"),
    ("TrajectoryCalculation.xyzR_ref_out", "RedundancySolutionCore.xyzR_in"),
    ("TrajectoryCalculation.redun_ref_out", "RedundancySolutionCore.redun_ref_in"),
    ("TrajectoryCalculation.plan_flag_out", "Planner.flag_arm_in"),
    ("Planner.plan_rarm_out", "TrajectoryCalculation.xyzR_R_final_in"),
    ("Planner.plan_larm_out", "TrajectoryCalculation.xyzR_L_final_in"),
    ("Planner.plan_odv_out", "TrajectoryCalculation.odv_final_in"),
    ("Planner.plan_relbow_out", "TrajectoryCalculation.relbow_final_in"),
    ("Planner.plan_lelbow_out", "TrajectoryCalculation.lelbow_final_in"),
    ("Planner.plan_waist_out", "TrajectoryCalculation.waist_final_in"),
}
SIMULATOR_CONNECTIONS = {
    ("SmartPalController.q_ref_out", "Simulator.q_ref_in"),
    ("SmartPalController.dq_ref_out", "Simulator.dq_ref_in"),
    ("SmartPalController.ddq_ref_out", "Simulator.ddq_ref_in"),
    ("Simulator.q_cur_out", "SmartPalController.q_cur_in"),
}


def test_the_system_file_wires_spec_section_5_3() -> None:
    description = read_system_file(SYSTEM_FILE)
    pairs = {(str(c.source), str(t)) for c in description.data_connections for t in c.targets}
    assert pairs == SPEC_CONNECTIONS | SIMULATOR_CONNECTIONS
    (service,) = description.service_connections
    assert (str(service.consumer), str(service.provider)) == (
        "Planner.toRedundancy",
        "RedundancySolutionCore.toRedundancy",
    )
    assert description.period_s == 0.01
    assert description.order == (
        "Simulator",
        "SmartPalController",
        "Planner",
        "TrajectoryCalculation",
        "RedundancySolutionCore",
    )
    system = load_system(SYSTEM_FILE)  # builds, connects and initializes every component
    assert [c.name for c in system.components] == list(description.order)
    assert system.transport.name == "inproc"


# ------------------------------------------------------------------ the short scenario
@pytest.fixture(scope="module")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any], int]:
    out = tmp_path_factory.mktemp("short")
    status = cli.main(["run", "short", "--out", str(out), "--no-video", "--no-progress"])
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return out, summary, status


def test_short_run_passes_every_phase(short_run: tuple[Path, dict[str, Any], int]) -> None:
    _, summary, status = short_run
    assert status == 0
    assert summary["transport"] == "inproc"
    assert summary["control_period_s"] == 0.01
    assert summary["simulated_s"] == pytest.approx(6.0, abs=0.05)  # 4 phases of 1.5 s
    assert summary["wall_s"] > 0
    assert summary["planner_finished"] and summary["failed_components"] == {}
    phases = summary["phases"]
    assert [(p["function"], p["type"], p["mode"]) for p in phases] == [
        (4, "RIGHT", 1),
        (5, "RIGHT", 2),
        (3, "LEFT", 0),
        (1, "DUAL", 0),
    ]
    for p in phases:
        assert p["passed"], (p["name"], p["failures"])
        assert p["limit_violations"] == 0
        assert p["max_tracking_error_mm"] <= 0.1
        assert p["max_tracking_error_deg"] <= 0.01
        assert 0.0 < p["converged_fraction"] <= 1.0
        assert p["rejected_cycles"] == 0
    held = {p["function"]: p["max_hold_drift_mm"] for p in phases}
    assert held[4] is not None and held[4] <= 0.5  # the kept right hand
    assert held[3] is not None and held[3] <= 0.5  # the held right hand
    assert held[5] is None and held[1] is None  # nothing held
    assert summary["passed"] is True


def test_short_run_writes_plots_and_the_log(short_run: tuple[Path, dict[str, Any], int]) -> None:
    from mcap.reader import make_reader

    from redundancy.apps.report.mcap_log import decode_string

    out, summary, _ = short_run
    for name in ("tracking_errors", "redundant_axes", "condition_number", "joint_limits"):
        png = out / "plots" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    system = load_system(SYSTEM_FILE)
    expected = {f"/{c.name}/{p}" for c in system.components for p in c.out_ports}
    with (out / "log.mcap").open("rb") as stream:
        reader = make_reader(stream)
        channels = {c.topic: c for c in reader.get_summary().channels.values()}  # type: ignore[union-attr]
        assert set(channels) == expected | {"/Planner/phase"}
        assert channels["/RedundancySolutionCore/q_ref_out"].message_encoding == "cdr"
        fields = channels["/RedundancySolutionCore/q_ref_out"].metadata["fields"]
        assert fields.startswith("vehicle_x [mm], vehicle_y [mm], vehicle_theta [deg]")
        assert (
            "SmartPalController.q_arm_ref_in"
            in (channels["/RedundancySolutionCore/q_ref_out"].metadata["readers"])
        )
    # the documented one-liner (docs/sample-system.md)
    q = np.array(
        [
            np.frombuffer(m.data, "<f8", offset=20)
            for _, _, m in make_reader(open(out / "log.mcap", "rb")).iter_messages(  # noqa: SIM115
                topics=["/RedundancySolutionCore/q_ref_out"]
            )
        ]
    )
    assert q.shape == (summary["steps"], 23)  # written every cycle from the first
    assert np.isfinite(q).all()
    phases = [
        json.loads(decode_string(m.data))
        for _, _, m in make_reader(open(out / "log.mcap", "rb")).iter_messages(  # noqa: SIM115
            topics=["/Planner/phase"]
        )
    ]
    assert [p["name"] for p in phases] == [p["name"] for p in summary["phases"]]


# -------------------------------------------------------------------------- the video
ONE_SECOND = """\
name: one-second
description: a single short phase, for the video test
initial:
  right_j1_deg: 20
  right_j2_deg: -10
  right_j4_deg: 60
  left_j1_deg: 20
  left_j2_deg: -10
  left_j4_deg: 60
phases:
  - name: "[1] CP RIGHT"
    function: 1
    type: RIGHT
    duration_s: 1.0
    right: {xyz_mm: [30, 0, 20], time_s: 0.6}
"""


def test_a_one_second_video(tmp_path: Path) -> None:
    from redundancy.sim.render import gl_status

    ok, why = gl_status()
    if not ok:
        pytest.skip(why)
    scenario = tmp_path / "one_second.yaml"
    scenario.write_text(dedent(ONE_SECOND), encoding="utf-8")
    options = RunOptions(
        scenario=str(scenario), out=tmp_path / "out", quick=True, log=False, progress=False
    )
    result = run_scenario(options, echo=lambda line: None)
    assert result.status == 0, result.summary["phases"]
    video = result.summary["video"]
    assert video["file"] == "video.mp4"
    assert video["frames"] == pytest.approx(16, abs=1)  # 1 s at 15 fps, frame 0 included
    mp4 = tmp_path / "out" / "video.mp4"
    assert mp4.stat().st_size > 1000
    import imageio.v2 as iio

    reader = iio.get_reader(str(mp4))
    frame = reader.get_data(0)
    reader.close()
    assert frame.shape == (240, 320, 3)


# ---------------------------------------------------------------------- failures
def test_a_failing_component_stops_the_run(tmp_path: Path) -> None:
    def break_trajectory(system: Any, context: Any) -> None:
        trajectory = system["TrajectoryCalculation"]
        original = trajectory.on_execute

        def on_execute(now: float) -> None:
            if now >= 0.5:
                raise RuntimeError("broken on purpose")
            original(now)

        trajectory.on_execute = on_execute

    lines: list[str] = []
    options = RunOptions(
        scenario="short", out=tmp_path, video=False, plots=False, progress=False,
        setup=break_trajectory,
    )  # fmt: skip
    result = run_scenario(options, echo=lines.append)
    assert result.status == 1
    summary = result.summary
    assert "broken on purpose" in summary["failed_components"]["TrajectoryCalculation"]
    assert summary["simulated_s"] == pytest.approx(0.51)  # stopped after the failing cycle
    assert summary["passed"] is False and summary["planner_finished"] is False
    assert any("TrajectoryCalculation failed" in line for line in lines)
    assert json.loads((tmp_path / "summary.json").read_text())["passed"] is False


def test_a_system_without_the_sample_components_is_refused(tmp_path: Path) -> None:
    system = tmp_path / "core_only.yaml"
    system.write_text(
        "components:\n  - {name: RedundancySolutionCore, type: RedundancySolutionCore}\n",
        encoding="utf-8",
    )
    lines: list[str] = []
    options = RunOptions(scenario="short", out=tmp_path / "out", system_file=system)
    result = run_scenario(options, echo=lines.append)
    assert result.status == 2
    assert "exactly one Planner" in lines[0]
