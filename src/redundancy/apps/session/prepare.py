"""From options to a runnable system: the system file with the run's overrides, the robot, the
scenario (checked for reach) and the scenario's initial state."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from redundancy.apps.session.options import MAX_AGE_PERIODS, RunOptions, SystemMismatchError
from redundancy.components.names import ComponentType

if TYPE_CHECKING:
    from redundancy.components.scenario import Scenario
    from redundancy.rtc import System, SystemDescription

__all__ = ["Prepared", "initial_state", "one_component", "prepare", "robot_spec", "with_overrides"]


@dataclasses.dataclass(frozen=True)
class Prepared:
    """A run ready to start: the scenario and the system description with the run's
    overrides."""

    scenario: Scenario
    description: SystemDescription


def prepare(options: RunOptions) -> Prepared:
    """Read the system file (with ``options.robot``), load the robot and the scenario, check
    every phase's targets for reach (``solve_ik``) and apply the run's overrides; a scenario
    generated for the robot is written to ``options.out/scenario.yaml``.

    Raises ``ScenarioError``, ``SystemFileError``, ``SystemMismatchError`` or ``RobotFileError``
    (nothing has run then)."""
    import redundancy.components  # noqa: F401  (registers the component types; sets MUJOCO_GL)
    from redundancy.components.scenario import load_scenario, scenario_path
    from redundancy.components.scenario_reach import check_reach
    from redundancy.model import DEFAULT_ROBOT, load_robot
    from redundancy.rtc import read_system_file

    given = {"robot": robot_spec(options.robot)} if options.robot is not None else None
    description = read_system_file(options.system_file, given)
    robot = load_robot(str(description.parameters.get("robot", DEFAULT_ROBOT)))
    scenario = load_scenario(options.scenario, robot)
    check_reach(scenario)  # every phase's targets within reach (solve_ik), else exit 2
    generated = scenario.file.startswith("<")
    path = Path(options.scenario) if generated else scenario_path(options.scenario)
    description = with_overrides(description, options, path)
    if generated and options.out is not None:  # what the planner plays, for the user
        options.out.mkdir(parents=True, exist_ok=True)
        from redundancy.components.scenario_generate import generate_scenario

        (options.out / "scenario.yaml").write_text(
            generate_scenario(robot, options.scenario), encoding="utf-8"
        )
    return Prepared(scenario, description)


def robot_spec(text: str) -> str:
    """A ``--robot`` value as every process reads it: a shipped name as it is, a robot file as
    an absolute path (the distributed processes may run elsewhere)."""
    from redundancy.model import shipped_robots

    if text in shipped_robots():
        return text
    return str(Path(text).resolve())


def initial_state(
    scenario: Any, robot: Any, gripper_deg: float
) -> tuple[list[float], tuple[float, float, float]]:
    """The scenario's initial virtual configuration (port units) through the controller's
    virtual → real map (``controller_model.JointMap``): the simulator's ``initial_q`` (23 real
    joints [rad], the gripper at the controller's ``gripper_deg``) and the vehicle pose (x [m],
    y [m], θ [rad]) that the simulator and the controller's odometry start from."""
    import numpy as np

    from redundancy.components.controller_model import JointMap, drive_of

    q_virtual = np.asarray(scenario.initial_q(), dtype=float) * robot.to_si
    joint_map = JointMap(robot, drive_of(robot))
    q_real = joint_map.real_of(q_virtual, np.zeros(robot.n_real))
    if robot.gripper_slot is not None:  # the controller's target
        q_real[robot.gripper_slot] = math.radians(gripper_deg)
    pose = [float(v) for v in q_virtual[joint_map.vehicle]] or [0.0, 0.0, 0.0]  # fixed: 0
    return [float(v) for v in q_real], (pose[0], pose[1], pose[2])


def with_overrides(
    description: SystemDescription, options: RunOptions, scenario: Path
) -> SystemDescription:
    """The system file's description with the run's period, scenario and simulator mode (and,
    with a period, a staleness bound ``max_age_s`` of at least :data:`MAX_AGE_PERIODS`
    periods)."""
    from redundancy.rtc import default_registry

    components = []
    for spec in description.components:
        config = dict(spec.config)
        parameters = (
            default_registry.get(spec.type_name).parameters()
            if spec.type_name in default_registry
            else {}
        )
        if options.period_s is not None and "period_s" in parameters:
            config["period_s"] = options.period_s
        if options.period_s is not None and "max_age_s" in parameters:
            bound = MAX_AGE_PERIODS * options.period_s
            default = float(parameters["max_age_s"].default)
            config["max_age_s"] = max(float(config.get("max_age_s", default)), bound)
        if spec.type_name == ComponentType.PLANNER:
            config["scenario"] = str(scenario)
        if spec.type_name == ComponentType.SIMULATOR and options.simulator_mode is not None:
            config["mode"] = options.simulator_mode
        components.append(dataclasses.replace(spec, config=config))
    period = options.period_s if options.period_s is not None else description.period_s
    return dataclasses.replace(description, components=tuple(components), period_s=period)


def one_component(system: System, kind: type[Any]) -> Any:
    """The one component of ``system`` of class ``kind`` (``SystemMismatchError`` otherwise)."""
    found = [c for c in system.components if isinstance(c, kind)]
    if len(found) != 1:
        raise SystemMismatchError(
            f"system {system.name!r}: the run needs exactly one {kind.__name__} component, "
            f"found {len(found)}"
        )
    return found[0]
