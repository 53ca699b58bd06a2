"""Is every phase of a scenario within reach? :func:`check_reach` asks
:func:`~redundancy.ik.solve_ik` before anything runs.

For each phase of the compiled plan (:func:`~redundancy.components.scenario_plan.compile_plan`),
in order, it solves the inverse kinematics of what the phase asks the robot to hold at its end —
from the configuration the previous phase ended in (the scenario's ``initial`` one first):

* mode 0 (functions 1–3): the hand targets of the phase's type with the phase's redundant-axis
  mask (an unselected elbow keeps its angle); with HOLD the other hand where it is;
* modes 1 and 2 (functions 4, 5): the hands of the type kept (mode 1) or at their targets
  (mode 2) with the vehicle, the torso and the type's elbows at the phase's targets.

The targets are the planner's (in each phase's frame O, with its control-point offsets). A
phase whose targets no configuration within the joint limits reaches is a :class:`ScenarioError`
naming the phase and how far off the best configuration found is. Not checked: the
redundant-axis limits a phase sets with ``setRedundantAxesLimit`` (only the robot's joint
limits), and whether the local, step-by-step motion of the core gets there.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..core.service_forms import selection_from
from ..core.types import Mode, RightLeft
from ..ik import ik_solver
from ..kinematics import OriginalFrame
from ..model import RobotDescription
from ..model.ports import poses_to_port
from .names import ComponentType
from .ports import port_catalog
from .scenario_model import ARM_OF_TYPE, Scenario
from .scenario_plan import Plan, PlannedPhase, compile_plan
from .scenario_yaml import Problem, ScenarioError

__all__ = ["PhaseReach", "check_reach", "phase_reach"]

PLANNER = ComponentType.PLANNER


class PhaseReach:
    """The outcome of one phase's check: ``success``, the errors of the best configuration
    (mm, degree) and that configuration (``q``, port units, odometry frame)."""

    def __init__(self, phase: PlannedPhase, result: Any, robot_name: str) -> None:
        self.phase = phase
        self.robot_name = robot_name
        self.result = result
        self.success: bool = bool(result.success)
        self.position_error_mm: float = float(result.position_error_mm)
        self.angle_error_deg: float = float(result.angle_error_deg)
        self.elbow_error_deg: float = float(result.elbow_error_deg)
        self.q: np.ndarray = np.asarray(result.q)

    def message(self) -> str:
        off = f"{self.position_error_mm:.1f} mm and {self.angle_error_deg:.2f}°"
        if self.elbow_error_deg > 0.01:
            off += f" (elbow {self.elbow_error_deg:.2f}°)"
        return (
            f"phase {self.phase.index} {self.phase.name!r} ({self.phase.function}, "
            f"{self.phase.type.name}): its targets are out of reach of {self.robot_name}: "
            f"the closest configuration within the joint limits is {off} off"
        )


def _frame(T: np.ndarray) -> OriginalFrame:
    return OriginalFrame(float(T[0, 3]), float(T[1, 3]), math.atan2(float(T[1, 0]), float(T[0, 0])))


def phase_reach(plan: Plan, robot: RobotDescription | None = None) -> list[PhaseReach]:
    """The check of every phase of ``plan`` (see the module), in order."""
    robot = robot if robot is not None else plan.scenario.robot
    solver = ik_solver(robot)
    catalog = port_catalog(robot)
    layout_out = catalog.layout(ComponentType.CORE, "xyzR_out")
    arms = tuple(solver.kinematics.arm_names)
    q = plan.scenario.initial_q()
    results: list[PhaseReach] = []
    for i, phase in enumerate(plan.phases):
        frame = _frame(plan.original_frames[i])
        xyzr = poses_to_port(layout_out, plan.expected_control_points[i])
        spec = phase.spec
        type_: RightLeft = phase.type
        mask: Any = None
        elbows: dict[str, float] = {}
        start = q.copy()
        if phase.mode == Mode.CP:
            if phase.hold_other_arm:
                type_ = RightLeft.DUAL
            if spec is not None and spec.redundancy is not None:
                selection = selection_from(robot, spec.redundancy)
                mask = selection if isinstance(selection, dict) else None
        else:
            mask = {name: False for name in robot.redundant_names}
            base = phase.values("plan_odv_out")
            if base is not None and robot.base_names:
                layout = catalog.layout(PLANNER, "plan_odv_out")
                x, y, theta = (base[layout.index(n)] for n in robot.base_names)
                ox, oy, ot = frame.to_odometry(x * 1e-3, y * 1e-3, math.radians(theta))
                odometry = (ox * 1e3, oy * 1e3, math.degrees(ot))
                for name, value in zip(robot.base_names, odometry, strict=True):
                    start[robot.index(name)] = value
            waist = phase.values("plan_waist_out")
            if waist is not None:
                layout = catalog.layout(PLANNER, "plan_waist_out")
                for name in robot.torso_names:
                    if not robot.is_dummy(name):
                        start[robot.index(name)] = waist[layout.index(name)]
            for arm in ARM_OF_TYPE[phase.type]:
                port = f"plan_{arm[0]}elbow_out"
                elbow = phase.values(port)
                if elbow is not None:
                    elbows[arm] = elbow[catalog.layout(PLANNER, port).index(f"{arm}_elbow")]
        offsets = plan.offsets[i] if plan.offsets else {a: np.eye(4) for a in arms}
        result = solver.solve(
            xyzr,
            type_,
            start,
            mask,
            seed=i,
            frame=frame,
            elbows_deg=elbows or None,
            offsets=offsets,
            timeout_s=2.0,
        )
        reach = PhaseReach(phase, result, robot.name)
        results.append(reach)
        q = reach.q if reach.success else start
    return results


def check_reach(scenario: Scenario, plan: Plan | None = None) -> Plan:
    """Compile ``scenario`` (unless ``plan`` is given) and check that every phase's targets are
    within reach; returns the plan. Raises :class:`ScenarioError` with one line per phase out of
    reach, at the phase's place in the file."""
    plan = plan if plan is not None else compile_plan(scenario)
    problems = [
        Problem(r.phase.spec.location if r.phase.spec is not None else None, r.message())
        for r in phase_reach(plan, scenario.robot)
        if not r.success
    ]
    if problems:
        raise ScenarioError(problems)
    return plan
