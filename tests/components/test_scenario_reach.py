"""The planner checks every phase's targets with solve_ik and refuses a phase out of reach."""

from __future__ import annotations

from pathlib import Path
from textwrap import dedent

import pytest

from redundancy.apps.cli import main
from redundancy.components.planner import Planner
from redundancy.components.scenario import ScenarioError, load_scenario, parse_scenario
from redundancy.components.scenario_plan import compile_plan
from redundancy.components.scenario_reach import check_reach, phase_reach

OUT_OF_REACH = dedent(
    """\
    name: out of reach
    description: the second phase sends the right hand 2 m up
    initial: {waist_ry_deg: 10, right_j1_deg: 20, right_j2_deg: -10, right_j4_deg: 60,
              left_j1_deg: 20, left_j2_deg: -10, left_j4_deg: 60}
    phases:
      - name: "fine"
        function: 1
        type: RIGHT
        duration_s: 1.0
        right: {xyz_mm: [40, 0, 20], time_s: 0.5}
      - name: "too high"
        function: 2
        type: RIGHT
        duration_s: 1.0
        redundancy: {vehicle_x: false, vehicle_y: false, vehicle_theta: false}
        right: {xyz_mm: [0, 0, 2000], time_s: 0.5}
    """
)


@pytest.mark.parametrize("name", ["default", "short"])
def test_the_bundled_scenarios_are_within_reach(name: str) -> None:
    plan = compile_plan(load_scenario(name))
    results = phase_reach(plan)
    assert len(results) == len(plan.phases)
    assert all(r.success for r in results), [r.message() for r in results if not r.success]
    assert check_reach(plan.scenario, plan) is plan


def test_a_phase_out_of_reach_is_refused_with_its_name_and_distance() -> None:
    scenario = parse_scenario(OUT_OF_REACH, "reach.yaml")
    with pytest.raises(ScenarioError) as error:
        check_reach(scenario)
    text = str(error.value)
    assert len(error.value.problems) == 1  # the first phase is fine
    assert "reach.yaml:" in text and "'too high'" in text and "out of reach" in text
    off_mm = float(text.split("limits is ")[1].split(" mm")[0])
    assert 500.0 < off_mm < 2000.0  # how far off the closest configuration is


def test_the_planner_refuses_it_when_it_loads() -> None:
    planner = Planner()
    with pytest.raises(ScenarioError, match="too high"):
        planner.load(parse_scenario(OUT_OF_REACH, "reach.yaml"))


def test_redundancy_run_exits_2_without_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "reach.yaml"
    path.write_text(OUT_OF_REACH)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-video"]) == 2
    printed = capsys.readouterr().out
    assert "too high" in printed and "out of reach" in printed
    assert not (out / "summary.json").exists()
