"""``redundancy run`` and its report package, without running the whole system: the command
line, the system-file overrides, the per-phase metrics on synthetic data, the timeline, the MCAP
encoding and the table."""

from __future__ import annotations

import argparse
import io
import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from redundancy.apps import cli, run, session
from redundancy.apps.report.mcap_log import VALUES_OFFSET, decode_values, encode_values
from redundancy.apps.report.metrics import (
    FINAL_WINDOW_S,
    PhaseInfo,
    RunData,
    Tolerances,
    evaluate_phases,
    rotation_angle_deg,
)
from redundancy.apps.report.summary import build_summary, phase_table
from redundancy.apps.session import prepare
from redundancy.components.ports import port_catalog
from redundancy.core import Mode, RightLeft
from redundancy.model import load_robot

FloatArray = npt.NDArray[np.float64]
PERIOD = 0.01
ROBOT = load_robot()
LAYOUT = port_catalog(ROBOT).layout("RedundancySolutionCore", "xyzR_out")
TOL = Tolerances(position_mm=0.1, angle_deg=0.01)


# ------------------------------------------------------------------------------ the CLI
def parse(*argv: str) -> argparse.Namespace:
    return cli.build_parser().parse_args(["run", *argv])


def test_run_is_a_command() -> None:
    assert "redundancy.apps.run" in cli.COMMANDS
    args = parse("short", "--out", "x", "--no-video", "--period", "0.001", "--quick")
    assert (args.scenario, args.out, args.no_video, args.period, args.quick) == (
        "short",
        Path("x"),
        True,
        0.001,
        True,
    )
    assert parse("--out", "x").scenario is None  # default scenario (short with --quick)


@pytest.mark.parametrize("period", ["0", "-1", "nan", "fast"])
def test_a_bad_period_is_a_usage_error(period: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        parse("--out", "x", "--period", period)
    assert exc.value.code == 2
    assert "--period" in capsys.readouterr().err


def test_out_is_required(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        parse("short")
    assert "--out" in capsys.readouterr().err


def test_a_missing_scenario_is_reported_without_running(tmp_path: Path) -> None:
    lines: list[str] = []
    options = session.RunOptions(scenario=str(tmp_path / "missing.yaml"), out=tmp_path / "out")
    result = session.run_scenario(options, echo=lines.append)
    assert result.status == 2
    assert "missing.yaml" in "\n".join(lines)
    assert not (tmp_path / "out").exists()


def test_overrides_set_the_period_everywhere_and_the_scenario() -> None:
    import redundancy.components  # noqa: F401  (registers the types)
    from redundancy.rtc import read_system_file

    description = read_system_file(session.SYSTEM_FILE)
    options = session.RunOptions(period_s=0.002, simulator_mode="dynamic")
    changed = prepare.with_overrides(description, options, Path("/x/short.yaml"))
    assert changed.period_s == 0.002
    configs = {spec.type_name: spec.config for spec in changed.components}
    for type_name in ("RedundancySolutionCore", "Simulator", "SmartPalController"):
        assert configs[type_name]["period_s"] == 0.002
    assert configs["Planner"]["scenario"] == "/x/short.yaml"
    assert configs["Simulator"]["mode"] == "dynamic"
    assert description.period_s == 0.01  # the parsed file itself is left alone


# -------------------------------------------------------------------------- the metrics
def identity_poses(n: int) -> FloatArray:
    """xyzR rows with both hands at (500, ∓200, 800) mm, identity rotations."""
    rows = np.zeros((n, len(LAYOUT)))
    for arm, y in enumerate((-200.0, 200.0)):
        rows[:, LAYOUT.position_index[arm]] = (500.0, y, 800.0)
        rows[:, LAYOUT.rotation_index[arm]] = np.eye(3).reshape(9)
    return rows


def synthetic(n: int, mode: Mode, kind: RightLeft, hold: bool) -> RunData:
    """A run of ``n`` cycles at rest: every quantity exactly at its target."""
    q = np.zeros((n, ROBOT.n_slots))
    for arm in ("right", "left"):
        j = ROBOT.arm_slots(arm)
        q[:, j[3]] = 60.0
    return RunData(
        time=np.arange(n) * PERIOD,
        phase=np.zeros(n, dtype=np.int64),
        core_state=np.tile([float(mode), float(kind), float(hold)], (n, 1)),
        xyzr_out=identity_poses(n),
        xyzr_ref=identity_poses(n),
        redun_cur=np.zeros((n, 8)),
        redun_ref=np.zeros((n, 8)),
        q_ref=q,
        status=np.tile([1.0, 0.1], (n, 1)),
        rejected=np.zeros((n, 1)),
        frame=np.zeros((n, 3)),
    )


def evaluate(data: RunData, function: int = 1) -> list:  # type: ignore[type-arg]
    kind = RightLeft(int(data.core_state[0, 1]))
    info = PhaseInfo("p", function, kind.name, int(data.core_state[0, 0]), 0.0)
    return evaluate_phases(data, [info], ROBOT, LAYOUT, PERIOD, TOL)


def test_a_phase_at_its_targets_passes() -> None:
    (result,) = evaluate(synthetic(100, Mode.CP, RightLeft.RIGHT, False))
    assert result.passed, result.failures
    assert result.max_tracking_error_mm == 0.0
    assert result.max_hold_drift_mm is None  # nothing is held
    assert result.converged_fraction == 1.0
    assert result.settle_time_s == 0.0
    assert result.end_s == pytest.approx(1.0)


def test_tracking_error_counts_in_the_final_window_only() -> None:
    data = synthetic(100, Mode.CP, RightLeft.RIGHT, False)
    data.xyzr_out[:50, 0] += 5.0  # 5 mm off early in the phase: a moving error only
    (result,) = evaluate(data)
    assert result.passed
    assert result.max_moving_error_mm == pytest.approx(5.0)
    assert result.settle_time_s == pytest.approx(0.5)
    data.xyzr_out[-1, 2] += 0.2  # 0.2 mm off at the end
    (result,) = evaluate(data)
    assert not result.passed
    assert result.max_tracking_error_mm == pytest.approx(0.2)
    assert result.settle_time_s is None


def test_the_other_hand_is_not_tracked_without_hold() -> None:
    data = synthetic(100, Mode.CP, RightLeft.RIGHT, False)
    data.xyzr_out[:, 12] += 3.0  # the left hand is not under control
    (result,) = evaluate(data)
    assert result.passed and result.max_tracking_error_mm == 0.0


def test_hold_drift_of_the_other_arm() -> None:
    data = synthetic(100, Mode.CP, RightLeft.RIGHT, True)
    data.xyzr_out[40:60, 13] += 0.3  # the held left hand drifts 0.3 mm while moving
    (result,) = evaluate(data, 3)
    assert result.max_hold_drift_mm == pytest.approx(0.3)
    assert result.rest_hold_drift_mm == 0.0
    assert result.passed
    data.xyzr_out[40:60, 13] += 0.3  # 0.6 mm > 0.5 mm
    (result,) = evaluate(data, 3)
    assert not result.passed
    assert any("hold drift" in f for f in result.failures)


def test_hold_drift_is_measured_in_the_odometry_frame() -> None:
    """A reset of O moves xyzR_out but not the hand: no drift."""
    data = synthetic(100, Mode.REDUNDANT, RightLeft.DUAL, False)
    data.frame[50:] = (0.1, 0.0, 0.0)  # O moves 100 mm forward
    data.xyzr_out[50:, LAYOUT.position_index[0][0]] -= 100.0
    data.xyzr_out[50:, LAYOUT.position_index[1][0]] -= 100.0
    data.xyzr_ref[50:] = data.xyzr_out[50:]
    (result,) = evaluate(data, 4)
    assert result.max_hold_drift_mm == pytest.approx(0.0, abs=1e-9)


def test_redundant_axes_are_tracked_in_modes_1_and_2() -> None:
    data = synthetic(100, Mode.REDUNDANT, RightLeft.RIGHT, False)
    elbow = {a.name: a.index for a in ROBOT.redundant}
    data.redun_ref[:, elbow["right_elbow"]] = 10.0  # not reached
    data.redun_ref[:, elbow["left_elbow"]] = 20.0  # not T's: ignored
    (result,) = evaluate(data, 4)
    assert result.max_tracking_error_deg == pytest.approx(10.0)
    data.redun_cur[:, elbow["right_elbow"]] = 10.0 - 360.0  # the same angle
    (result,) = evaluate(data, 4)
    assert result.max_tracking_error_deg == pytest.approx(0.0, abs=1e-9)


def test_references_moving_until_the_end_fail() -> None:
    data = synthetic(100, Mode.CP, RightLeft.RIGHT, False)
    data.xyzr_ref[:, 0] += np.linspace(0, 1, 100)
    data.xyzr_out[:] = data.xyzr_ref
    (result,) = evaluate(data)
    assert not result.passed
    assert result.rest_s == pytest.approx(PERIOD)
    assert f"last {FINAL_WINDOW_S:g} s" in result.failures[0]


def test_limit_violations_count_ranges_and_speeds() -> None:
    data = synthetic(100, Mode.CP, RightLeft.RIGHT, False)
    j4 = ROBOT.arm_slots("right")[3]
    data.q_ref[10, j4] = 200.0  # beyond J4's upper limit (129°), and two jumps
    (result,) = evaluate(data)
    assert result.limit_violations == 3
    data = synthetic(100, Mode.CP, RightLeft.RIGHT, False)
    vx, vy = ROBOT.index("vehicle_x"), ROBOT.index("vehicle_y")
    data.q_ref[20:, vx] = 8.0  # 8 mm in 10 ms: 0.8 m/s, within 1 m/s …
    data.q_ref[20:, vy] = 8.0  # … but 1.13 m/s together
    (result,) = evaluate(data)
    assert result.limit_violations == 1


def test_rotation_angle() -> None:
    c, s = math.cos(0.3), math.sin(0.3)
    rz = np.array([[[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]])
    assert rotation_angle_deg(np.eye(3)[None], rz)[0] == pytest.approx(math.degrees(0.3))
    flip = np.diag([1.0, -1.0, -1.0])[None]
    assert rotation_angle_deg(np.eye(3)[None], flip)[0] == pytest.approx(180.0)


# ----------------------------------------------------------------------- log, summary
def test_port_messages_decode_with_the_documented_offset() -> None:
    data = (1.5, -2.25, 3e-9)
    message = encode_values(data)
    assert decode_values(message) == data
    assert np.frombuffer(message, "<f8", offset=VALUES_OFFSET).tolist() == list(data)
    assert message[:4] == b"\x00\x01\x00\x00"  # CDR little endian
    assert len(message) == VALUES_OFFSET + 8 * len(data)


def test_summary_and_table() -> None:
    (result,) = evaluate(synthetic(100, Mode.CP, RightLeft.RIGHT, False))
    summary = build_summary(
        transport="inproc",
        period_s=PERIOD,
        simulated_s=1.0,
        wall_s=0.25,
        phases=[result],
        tolerances=TOL,
    )
    assert summary["realtime_factor"] == 4.0 and summary["passed"] is True
    phase = summary["phases"][0]
    for key in (
        "name",
        "function",
        "type",
        "mode",
        "max_tracking_error_mm",
        "max_tracking_error_deg",
        "max_hold_drift_mm",
        "converged_fraction",
        "limit_violations",
        "passed",
    ):
        assert key in phase
    out = io.StringIO()
    print("\n".join(phase_table([result])), file=out)
    assert "passed" in out.getvalue() and "RIGHT" in out.getvalue()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--namespace", "lab"], "--namespace needs --distributed"),
        (["--distributed", "--namespace", "1bad"], "--namespace:"),
    ],
)
def test_namespace_errors_are_usage_errors(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run.run(parse("short", "--out", "x", *argv)) == 2
    assert message in capsys.readouterr().err


def test_the_timeline_assigns_cycles_to_phases_by_the_calls_served() -> None:
    """A phase starts with the first core cycle after its first call was served: the cycle's
    ``config_calls`` exceeds the calls of the phases before it."""
    from redundancy.apps.report.timeline import Timeline
    from redundancy.components.core_component import state_layout
    from redundancy.components.scenario import load_scenario
    from redundancy.components.scenario_plan import compile_plan

    plan = compile_plan(load_scenario("short"))
    calls = [len(p.calls) for p in plan.phases]
    layout = state_layout(ROBOT)
    timeline = Timeline(layout, plan.phases)
    served = 0
    starts: list[float] = []
    for k in range(6000):  # more rows than the initial buffer: it grows
        t = 0.01 * k
        is_start = k % 1000 == 5 and k // 1000 < len(calls)
        if is_start:  # the core served the calls of the next phase before this cycle
            starts.append(t)
            served += calls[k // 1000]
        row = np.zeros(len(layout))
        row[layout.header["time"]] = t
        row[layout.header["config_calls"]] = served
        started = timeline.add(row)
        assert len(started) == (1 if is_start else 0)
    assert [p.start_s for p in timeline.phases] == starts
    assert [p.name for p in timeline.phases] == [p.name for p in plan.phases]
    data = timeline.run_data()
    assert data.phase[0] == -1 and data.phase[-1] == len(calls) - 1
    assert timeline.phase_end_s(1) == pytest.approx(starts[1] + plan.phases[1].duration_s)
    assert len(timeline.run_data(until_s=starts[2]).time) == round(starts[2] / 0.01)


# ------------------------------------------------------------------------------ under jitter
ISSUE_JITTER = "late=0.1:1-3,skip=0.02,double=0.02,seed=1"
"""10 % of every component's cycles late by 1–3 periods (then caught up), 2 % lost, 2 % twice."""


@pytest.mark.parametrize(
    "spec", [ISSUE_JITTER, "late=0.1:1-3,skip=0.02,double=0.02,overrun=0.01:1-5,seed=2"]
)
def test_the_default_scenario_passes_under_injected_jitter(spec: str) -> None:
    """Late, lost, doubled (and overrunning) cycles of every component, seeded: every phase
    passes with the spec's tolerances, every core cycle is in the timeline (no velocity limit
    broken between two commands), and the summary counts what was injected."""
    from redundancy.rtc import JitterModel

    result = session.run_scenario(
        session.RunOptions(
            "default",
            out=None,
            video=False,
            progress=False,
            log=False,
            plots=False,
            jitter=JitterModel.parse(spec),
        ),
        lambda line: None,
    )
    assert result.status == 0
    assert len(result.phases) == 14
    failed = {p.name: p.failures for p in result.phases if not p.passed}
    assert not failed
    for phase in result.phases:
        assert phase.limit_violations == 0
        if phase.max_hold_drift_mm is not None:
            assert phase.max_hold_drift_mm <= 0.5
    jitter = result.summary["jitter"]
    assert jitter["model"] == JitterModel.parse(spec).to_text()
    events = jitter["events"]["RedundancySolutionCore"]
    steps = result.summary["steps"]
    assert events["late"] > 0.05 * steps and events["skip"] > 0 and events["double"] > 0


def test_the_plots_get_one_range_per_limit_change(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The redundant-axis ranges handed to the plots change only when a service call changes
    them (a new entry every cycle made the plots of a 1 ms run take minutes)."""
    import redundancy.apps.report.plots as plots

    seen: list[Any] = []
    real = plots.write_plots

    def spy(*args: Any, **kwargs: Any) -> Any:
        seen.append(args[7])
        return real(*args, **kwargs)

    monkeypatch.setattr(plots, "write_plots", spy)
    options = session.RunOptions("short", out=tmp_path, video=False, progress=False, log=False)
    result = session.run_scenario(options, lambda line: None)
    assert result.status == 0 and len(seen) == 1
    changes = seen[0]
    assert 1 <= len(changes) <= len(result.phases) + 1, len(changes)
    assert all(a.time_s < b.time_s for a, b in itertools.pairwise(changes))
    assert (tmp_path / "plots" / "redundant_axes.png").is_file()
