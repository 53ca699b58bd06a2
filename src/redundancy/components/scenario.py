"""Scenario files of the sample system: what the Planner plays (format: ``docs/scenarios.md``).

A scenario is a YAML file with an ``initial`` configuration of the virtual model and a list of
``phases``. Each phase selects one motion function of the specification (1–5, spec §1 and §3)
for an arm type (RIGHT, LEFT, DUAL), lasts ``duration_s`` seconds, makes the service calls of
that function at its start and sends final targets (hands, vehicle, elbows, waist) with their
interpolation times. Units are part of every key (``xyz_mm``, ``rpy_deg``, ``time_s``,
``theta_deg`` …) and are the ports' units: mm and degree.

:func:`load_scenario` reads a file (or a bundled scenario by name: :func:`bundled_scenarios`) and
checks it completely before anything runs: first against the JSON schema
``data/scenarios/scenario.schema.json`` (keys, units, kinds of values, lengths, ranges), then
the rules of the specification (which mode and HOLD a function implies, which (function, type)
pairs exist, which targets and calls a function uses) and the numbers themselves (finite,
orthonormal rotations, joint limits of the initial configuration, targets that end within their
phase). Every problem is reported in one :class:`ScenarioError`, a ``file:line:column:`` line
each.

:func:`compile_plan` (module :mod:`.scenario_plan`) turns a checked scenario into the timeline of
service calls and port values the Planner component writes.

Modules: this one reads files; :mod:`.scenario_model` holds the checked data,
:mod:`.scenario_check` the rules beyond the schema, :mod:`.scenario_schema` the schema,
:mod:`.scenario_yaml` located YAML and the error type.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..model import RobotDescription, load_robot
from .scenario_check import ScenarioBuilder
from .scenario_model import ROTATION_INPUT_TOLERANCE, Scenario, rpy_to_matrix
from .scenario_schema import path_text, schema_problems
from .scenario_yaml import Problem, ScenarioError, iter_numbers, read_located

__all__ = [
    "ROTATION_INPUT_TOLERANCE",
    "SCENARIO_DIR",
    "Scenario",
    "ScenarioError",
    "bundled_scenarios",
    "initial_configuration",
    "load_scenario",
    "parse_scenario",
    "rpy_to_matrix",
    "scenario_path",
]  # the scenario's data types: .scenario_model

SCENARIO_DIR = Path(__file__).parent / "data" / "scenarios"
"""Where the bundled scenarios (``default.yaml``, ``short.yaml``) and the schema live."""


def bundled_scenarios() -> list[str]:
    """Names of the bundled scenarios (``default``, ``short``, …)."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def scenario_path(source: str | Path) -> Path:
    """The file of ``source``: a bundled name (``"default"``) or a path."""
    text = str(source)
    if isinstance(source, str) and "/" not in text and "\\" not in text and "." not in text:
        bundled = SCENARIO_DIR / f"{text}.yaml"
        if bundled.is_file():
            return bundled
        raise ScenarioError(
            [
                Problem(
                    None,
                    f"no bundled scenario {text!r}: expected one of "
                    f"{', '.join(bundled_scenarios())} or the path of a .yaml file",
                )
            ]
        )
    return Path(source)


def load_scenario(source: str | Path, robot: RobotDescription | None = None) -> Scenario:
    """Read and check a scenario: a bundled name (``"default"``, ``"short"``) or a file path,
    for ``robot`` (default: SmartPal5). The bundled files are SmartPal5's: on any other robot a
    bundled name is the scenario generated for it
    (:func:`~redundancy.components.scenario_generate.generate_scenario`).

    Raises :class:`ScenarioError` listing every problem, each at its ``file:line:column``."""
    from .scenario_generate import GENERATED, generate_scenario, is_default_robot

    text_source = str(source)
    if robot is not None and text_source in GENERATED and not is_default_robot(robot):
        name = f"<{text_source} scenario generated for {robot.name}>"
        return parse_scenario(generate_scenario(robot, text_source), name, robot)
    path = scenario_path(source)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ScenarioError(
            [Problem(None, f"cannot read scenario {str(path)!r}: {error}")]
        ) from None
    return parse_scenario(text, str(path), robot)


def parse_scenario(
    text: str, file: str = "<scenario>", robot: RobotDescription | None = None
) -> Scenario:
    """Check the YAML ``text`` of a scenario (``file`` names it in messages) and return it."""
    robot = robot if robot is not None else load_robot()
    data, locs = read_located(text, file)
    problems = [
        Problem(locs.value(path), f"{path_text(path)}: expected a finite number, got {value!r}")
        for path, value in iter_numbers(data)
        if not math.isfinite(value)
    ]
    problems += schema_problems(data, locs)
    builder = ScenarioBuilder(data, locs, robot)
    initial = builder.initial()  # its problems are reported with the schema's, too
    if problems:
        raise ScenarioError([*problems, *builder.problems])
    return builder.build(initial)  # raises with every problem of initial and the phases


def initial_configuration(
    source: str | Path, robot: RobotDescription | None = None
) -> npt.NDArray[np.float64]:
    """The initial virtual-model configuration of a scenario (port units: mm, deg)."""
    return load_scenario(source, robot).initial_q()
