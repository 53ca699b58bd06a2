"""``redundancy run --robot``: the sample system on every shipped robot (and a synthetic
fixed-base one), playing the scenario generated for it, in-process; one distributed run on
TIAGo++ (differential base, no drive: the base is real slots; named service forms over DDS)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader

from redundancy.apps.cli import main
from redundancy.apps.session import RunOptions, RunResult, run_scenario
from redundancy.components.ports import port_catalog
from redundancy.components.scenario import load_scenario
from redundancy.components.scenario_generate import generate_scenario
from redundancy.model import load_robot, shipped_robots
from tests.model.robot_files import synthetic_robot, write_robot

OTHER_ROBOTS = [name for name in shipped_robots() if name != "smartpal5"]
PAIRS = {
    (1, "RIGHT"), (1, "LEFT"), (1, "DUAL"), (2, "RIGHT"), (2, "LEFT"), (2, "DUAL"),
    (3, "RIGHT"), (3, "LEFT"), (4, "RIGHT"), (4, "LEFT"), (4, "DUAL"), (5, "RIGHT"),
    (5, "LEFT"), (5, "DUAL"),
}  # fmt: skip
"""Every (function, type) pair of spec §3."""


def quiet(line: str) -> None:
    """Swallow the run's printed table."""


def run(robot: str, out: Path | None, scenario: str = "short", **options: object) -> RunResult:
    defaults: dict[str, object] = {"video": False, "plots": False, "progress": False}
    return run_scenario(
        RunOptions(scenario, out=out, robot=robot, **{**defaults, **options}),  # type: ignore[arg-type]
        quiet,
    )


def passes_everything(result: RunResult) -> None:
    why = {p.name: p.failures for p in result.phases if not p.passed}
    assert result.status == 0, (result.summary.get("failed_components"), why)
    assert {(p.function, p.type) for p in result.phases} == PAIRS
    for phase in result.phases:
        assert phase.passed and phase.limit_violations == 0, phase.name
        assert phase.max_tracking_error_mm is not None and phase.max_tracking_error_mm <= 0.1
        if phase.max_hold_drift_mm is not None:
            assert phase.max_hold_drift_mm <= 0.5, phase.name


@pytest.fixture(scope="module")
def tiago_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunResult, Path]:
    """TIAGo++ with the log and the plots (the other robots without: the same code)."""
    out = tmp_path_factory.mktemp("tiago_dual")
    return run("tiago_dual", out, plots=True, quick=True), out


def test_tiago_plays_every_pair_from_home(tiago_run: tuple[RunResult, Path]) -> None:
    passes_everything(tiago_run[0])


@pytest.mark.parametrize("robot", [r for r in OTHER_ROBOTS if r != "tiago_dual"])
def test_every_robot_plays_every_pair_from_home(robot: str) -> None:
    passes_everything(run(robot, None, log=False))


def test_a_fixed_base_robot_plays_every_pair(tmp_path: Path) -> None:
    path = write_robot(tmp_path, synthetic_robot())
    result = run(str(path), None, log=False)
    passes_everything(result)
    assert result.summary["robot"] == "Synthetic"


def test_the_outputs_are_labelled_with_the_robots_names(tiago_run: tuple[RunResult, Path]) -> None:
    result, out = tiago_run
    robot = load_robot("tiago_dual")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"] == "TIAGo++" and summary["robot_file"] == str(robot.source)
    assert summary["scenario"] == "short"
    # the generated scenario the planner played, for the user, as a scenario file
    written = load_scenario(out / "scenario.yaml", robot)
    assert [p.name for p in written.phases] == [p.name for p in result.phases]
    assert (out / "scenario.yaml").read_text() == generate_scenario(robot, "short")
    with (out / "log.mcap").open("rb") as f:
        reader = make_reader(f)
        summary_record = reader.get_summary()
        assert summary_record is not None
        channels = {c.topic: c for c in summary_record.channels.values()}
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert metadata["run"]["robot"] == "TIAGo++"
    fields = channels["/RedundancySolutionCore/q_ref_out"].metadata["fields"]
    assert fields.startswith("base_x [mm], base_y [mm], base_theta [deg], torso_lift [mm]")
    assert "arm_right_1_joint [deg]" in fields
    real = channels["/Simulator/q_cur_out"].metadata["fields"]
    assert real.startswith("base_x [m], base_y [m], base_theta [rad], torso_lift_joint [m]")
    redundant = channels["/RedundancySolutionCore/redun_cur_out"].metadata["fields"]
    assert redundant.split(", ")[:4] == ["base_x [mm]", "base_y [mm]", "base_theta [deg]",
                                         "torso_lift [mm]"]  # fmt: skip
    assert (out / "plots" / "redundant_axes.png").is_file()


def test_the_differential_base_never_moves_sideways(tiago_run: tuple[RunResult, Path]) -> None:
    """The simulated base of TIAGo++ (real slots x, y, θ) keeps the no-sideways rule."""
    _, out = tiago_run
    robot = load_robot("tiago_dual")
    layout = port_catalog(robot).layout("Simulator", "q_cur_out")
    with (out / "log.mcap").open("rb") as f:
        q = np.array(
            [
                np.frombuffer(m.data, "<f8", offset=20)
                for _, _, m in make_reader(f).iter_messages(topics=["/Simulator/q_cur_out"])
            ]
        )
    x, y, theta = (q[:, layout.index(n)] for n in ("base_x", "base_y", "base_theta"))
    assert np.ptp(x) > 0.05 and np.ptp(theta) > 0.05  # it drove and turned
    mid = theta[:-1] + np.diff(theta) / 2
    lateral = -np.sin(mid) * np.diff(x) + np.cos(mid) * np.diff(y)
    assert np.abs(lateral).max() < 1e-9


def test_generated_scenarios_differ_by_robot_and_smartpal_keeps_its_files() -> None:
    smartpal = load_scenario("default", load_robot("smartpal5"))
    assert smartpal.file.endswith("default.yaml") and len(smartpal.phases) == 14
    for name in OTHER_ROBOTS:
        robot = load_robot(name)
        for variant, duration in (("default", 3.0), ("short", 1.5)):
            scenario = load_scenario(variant, robot)
            assert scenario.file.startswith("<") and robot.name in scenario.file
            assert {p.duration_s for p in scenario.phases} == {duration}
            assert {(p.function, p.type.name) for p in scenario.phases} == PAIRS
            np.testing.assert_allclose(scenario.initial_q(), robot.home_port())
    differential = yaml.safe_load(generate_scenario(load_robot("tiago_dual")))
    targets = [p["vehicle"] for p in differential["phases"] if "vehicle" in p]
    assert all(len(set(t) - {"time_s"}) == 1 for t in targets)  # x or θ, one at a time


def test_a_bad_robot_file_is_reported_without_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = synthetic_robot()
    doc["arms"]["right"]["hand"] = "right_palm"
    path = write_robot(tmp_path, doc)
    status = main(["run", "--robot", str(path), "--out", str(tmp_path / "out"), "--no-video"])
    assert status == 2
    err = capsys.readouterr()
    assert f"{path}:" in err.out + err.err and "arms.right.hand" in err.out + err.err
    assert not (tmp_path / "out" / "summary.json").exists()


def test_a_scenario_with_another_robots_names_is_refused(tmp_path: Path) -> None:
    result = run("pr2", tmp_path, scenario=str(_smartpal_file()))
    assert result.status == 2 and not result.phases


def _smartpal_file() -> Path:
    from redundancy.components.scenario import scenario_path

    return scenario_path("short")


def test_distributed_on_tiago(tmp_path: Path) -> None:
    """Five processes over DDS on TIAGo++: the robot flows to every process through the system
    file's parameter; the named service forms (the mask of [2], the limits of [3]) cross DDS.
    Four phases of the generated default (3 s each: a stall of a process on a loaded machine
    still leaves time to converge); the same results as in-process."""
    robot = load_robot("tiago_dual")
    doc = yaml.safe_load(generate_scenario(robot, "default"))
    doc["phases"] = [doc["phases"][i] for i in (0, 1, 7, 8)]  # [4], [5], [2], [3] RIGHT
    scenario = tmp_path / "tiago.yaml"
    scenario.write_text(yaml.safe_dump(doc, sort_keys=False))
    inproc = run("tiago_dual", None, scenario=str(scenario), log=False)
    out = tmp_path / "dds"
    distributed = run("tiago_dual", out, scenario=str(scenario), distributed=True)
    why = {p.name: p.failures for p in distributed.phases if not p.passed}
    assert distributed.status == 0, (distributed.summary.get("failed_components"), why)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["transport"] == "dds" and summary["robot"] == "TIAGo++"
    tol = inproc.summary["tolerances"]
    assert [p.function for p in distributed.phases] == [4, 5, 2, 3]
    for mine, theirs in zip(distributed.phases, inproc.phases, strict=True):
        assert mine.passed and theirs.passed, mine.name
        assert mine.max_tracking_error_mm is not None and theirs.max_tracking_error_mm is not None
        assert abs(mine.max_tracking_error_mm - theirs.max_tracking_error_mm) <= tol["tracking_mm"]
