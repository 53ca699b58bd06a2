"""A checked scenario as a timeline: the service calls and port values of every phase.

:func:`compile_plan` runs once, before the system starts. The Planner cannot read the robot's
current pose (its only in-port is the trajectory module's clock), so the targets are computed
from what the scenario says alone:

* the initial control-point poses, elbow angles ψ and vehicle coordinates come from the
  scenario's ``initial`` configuration through :class:`~redundancy.kinematics.Kinematics`;
* a target with ``reference: previous`` is relative to the previous target of the same thing
  (the initial value before any), so targets accumulate phase after phase; ``initial`` is
  relative to the initial value; ``absolute`` gives the value itself;
* ``setControlPointOffset`` keeps the hand frame where it was believed to be and moves the
  control point with the offset; ``resetOriginalFrame`` re-expresses everything in the vehicle
  frame at the vehicle's previous target (the new O).

Every phase of mode 0 or 2 sends a target for each hand of its type (the previous target when the
file gives none), and every phase of mode 1 or 2 a target for each redundant axis of its type
(vehicle, waist, the type's elbows), so the trajectory module interpolates from the robot's
current value to a known target even when the robot was moved by the redundancy resolution in
between. Such implied targets take the longest interpolation time of the phase's own targets, or
half the phase when it gives none.

All values are in port units: mm, degree, row-major rotations, seconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ..core.core import RedundancySolutionCore
from ..core.service_forms import has_idl_axes
from ..core.types import Mode, RedundantAxesMask, RedundantLimit, RightLeft
from ..kinematics import Kinematics
from ..model import RobotDescription
from ..model.ports import PortLayout, pose_to_final_target, transform_to_hg_matrix
from .names import ComponentType
from .ports import port_catalog
from .scenario_model import ARM_OF_TYPE, PhaseHeader, PhaseSpec, Reference, Scenario

__all__ = ["IDL_OPERATIONS", "TARGET_PORTS", "Plan", "PlannedPhase", "ServiceCall", "compile_plan"]

Matrix = npt.NDArray[np.float64]

IDL_OPERATIONS: Mapping[str, str] = {
    "select_mode": "selectMode",
    "select_redundancy": "selectRedundancy",
    "set_control_point_offset": "setControlPointOffset",
    "set_redundant_axes_limit": "setRedundantAxesLimit",
    "reset_original_frame": "resetOriginalFrame",
}
"""Python (snake_case) operation names of ``RedundancyConfig`` → IDL names (spec §2)."""

TARGET_PORTS: tuple[str, ...] = (
    "plan_rarm_out",
    "plan_larm_out",
    "plan_odv_out",
    "plan_relbow_out",
    "plan_lelbow_out",
    "plan_waist_out",
)
"""The Planner's out-ports (spec §5), in the order a phase writes them."""

_HAND_PORT = {"right": "plan_rarm_out", "left": "plan_larm_out"}
_ELBOW_PORT = {"right": "plan_relbow_out", "left": "plan_lelbow_out"}
PLANNER = ComponentType.PLANNER


@dataclass(frozen=True)
class ServiceCall:
    """One ``RedundancyConfig`` operation with its arguments (port units)."""

    operation: str
    args: tuple[Any, ...] = ()

    @property
    def idl_name(self) -> str:
        """The operation's IDL name (``selectMode`` …)."""
        return IDL_OPERATIONS[self.operation]

    def __str__(self) -> str:
        def show(a: Any) -> str:
            if isinstance(a, RightLeft | Mode):
                return a.name
            return repr(a)

        return f"{self.idl_name}({', '.join(show(a) for a in self.args)})"


@dataclass(frozen=True)
class PlannedPhase(PhaseHeader):
    """What the Planner does at the start of one phase.

    ``start_s``/``end_s`` are on the trajectory module's clock [s]. ``calls`` are made in order
    at the start; ``writes`` are ``(port, values)`` pairs in the port layouts of spec §5 (a hand:
    x, y, z [mm], R row-major, time [s]; the vehicle: x, y [mm], θ [deg], time; an elbow: ψ
    [deg], time; the waist: rx, ry, rz [deg], time), written once — at the start, or one cycle
    later when ``writes_delayed`` (the phase changed a control point or the frame O, and the
    trajectory module must first see the current poses in the new terms)."""

    start_s: float
    duration_s: float
    calls: tuple[ServiceCall, ...]
    writes: tuple[tuple[str, tuple[float, ...]], ...]
    writes_delayed: bool = False
    spec: PhaseSpec | None = field(default=None, repr=False, compare=False)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def values(self, port: str) -> tuple[float, ...] | None:
        """The values this phase writes on ``port`` (None if it writes nothing there)."""
        for name, values in self.writes:
            if name == port:
                return values
        return None


@dataclass(frozen=True)
class Plan:
    """The timeline of a scenario. ``expected_control_points`` holds, per phase, the
    control-point poses (arms in the description's order: right, left) [4×4,
    m, in the frame O of that phase] the planner believes the hands have at the phase's end."""

    scenario: Scenario
    phases: tuple[PlannedPhase, ...]
    expected_control_points: tuple[Matrix, ...] = field(repr=False, compare=False, default=())
    original_frames: tuple[Matrix, ...] = field(repr=False, compare=False, default=())
    """Per phase, the frame O the phase's targets are in (4×4, m, in the odometry frame)."""
    offsets: tuple[dict[str, Matrix], ...] = field(repr=False, compare=False, default=())
    """Per phase, the control-point offsets by arm (4×4, m, in the hand frame)."""

    @property
    def total_duration_s(self) -> float:
        return self.phases[-1].end_s if self.phases else 0.0

    def phase_at(self, t: float) -> PlannedPhase | None:
        """The phase running at ``t`` [s] on the trajectory's clock (None outside)."""
        for phase in self.phases:
            if phase.start_s <= t < phase.end_s:
                return phase
        return None


def _planar(x_mm: float, y_mm: float, theta_deg: float) -> Matrix:
    c, s = math.cos(math.radians(theta_deg)), math.sin(math.radians(theta_deg))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[0, 3], T[1, 3] = x_mm * 1e-3, y_mm * 1e-3
    return T


def _xy_theta(T: Matrix) -> tuple[float, float, float]:
    return (
        float(T[0, 3] * 1e3),
        float(T[1, 3] * 1e3),
        math.degrees(math.atan2(float(T[1, 0]), float(T[0, 0]))),
    )


def _pose(xyz_mm: tuple[float, float, float], rotation: tuple[float, ...]) -> Matrix:
    T = np.eye(4)
    T[:3, :3] = np.reshape(rotation, (3, 3))
    T[:3, 3] = np.asarray(xyz_mm) * 1e-3
    return T


class _Belief:
    """What the planner assumes the robot does: it reaches every target it is sent. Poses are
    4×4 in metres in the current frame O; the redundant axes are in port units."""

    def __init__(self, scenario: Scenario, robot: RobotDescription) -> None:
        q = scenario.initial_q()
        kin = Kinematics(robot)
        kin.update(q * robot.to_si)
        self.arms = tuple(kin.arm_names)
        self.hand_initial = {a: kin.control_point[i].copy() for i, a in enumerate(self.arms)}
        self.offset = {a: np.eye(4) for a in self.arms}
        self.cp = {a: T.copy() for a, T in self.hand_initial.items()}  # control points, O
        self.elbow = {a: math.degrees(float(kin.swivel[i])) for i, a in enumerate(self.arms)}
        self.elbow_initial = dict(self.elbow)
        torso = robot.torso_names
        self.dummies = {n: float(q[robot.index(n)]) for n in torso if robot.is_dummy(n)}
        moving = [n for n in torso if not robot.is_dummy(n)]
        self.waist_axis = moving[0] if moving else None  # the axis a phase's "waist" moves
        self.waist = float(q[robot.index(self.waist_axis)]) if self.waist_axis else 0.0
        self.waist_initial = self.waist
        self.base_names = robot.base_names
        vx, vy, vt = (
            (float(q[robot.index(n)]) for n in self.base_names)
            if robot.base_names
            else (0.0, 0.0, 0.0)
        )
        self.vehicle_initial_odom = _planar(vx, vy, vt)
        self.vehicle = (vx, vy, vt)  # in O
        self.o_in_odom = np.eye(4)  # frame O in the odometry frame

    def initial_cp(self, arm: str) -> Matrix:
        """The initial control point (hand frame ∘ current offset) in the current O."""
        T: Matrix = np.linalg.inv(self.o_in_odom) @ self.hand_initial[arm] @ self.offset[arm]
        return T

    def initial_vehicle(self) -> tuple[float, float, float]:
        x, y, _ = _xy_theta(np.linalg.inv(self.o_in_odom) @ self.vehicle_initial_odom)
        theta_o = math.degrees(math.atan2(float(self.o_in_odom[1, 0]), float(self.o_in_odom[0, 0])))
        _, _, theta_init = _xy_theta(self.vehicle_initial_odom)
        return x, y, theta_init - theta_o

    def set_offset(self, arm: str, offset: Matrix) -> None:
        self.cp[arm] = self.cp[arm] @ np.linalg.inv(self.offset[arm]) @ offset
        self.offset[arm] = offset

    def reset_frame(self) -> None:
        V = _planar(*self.vehicle)
        self.o_in_odom = self.o_in_odom @ V
        inv = np.linalg.inv(V)
        for arm in self.arms:
            self.cp[arm] = inv @ self.cp[arm]
        self.vehicle = (0.0, 0.0, 0.0)


def _final(layout: PortLayout, values: Mapping[str, float]) -> tuple[float, ...]:
    out = np.zeros(len(layout))
    for name, value in values.items():
        out[layout.index(name)] = value
    return tuple(float(v) for v in out)


def compile_plan(scenario: Scenario, robot: RobotDescription | None = None) -> Plan:
    """The service calls and final targets of every phase of ``scenario`` (see the module
    documentation for how targets are computed)."""
    robot = robot if robot is not None else scenario.robot
    catalog = port_catalog(robot)
    layouts = {port: catalog.layout(PLANNER, port) for port in TARGET_PORTS}
    belief = _Belief(scenario, robot)
    default_limits = RedundancySolutionCore(robot=robot).default_limits_by_axis()
    idl = has_idl_axes(robot)  # SmartPal5: the IDL structures; any other robot: named forms
    phases: list[PlannedPhase] = []
    expected: list[Matrix] = []
    frames: list[Matrix] = []
    offsets: list[dict[str, Matrix]] = []
    for spec in scenario.phases:
        calls = [ServiceCall("select_mode", (spec.mode, spec.type, spec.hold_other_arm))]
        if spec.mode == Mode.CP:
            mask: RedundantAxesMask | dict[str, bool]
            if idl:
                given = spec.redundancy
                mask = given if isinstance(given, RedundantAxesMask) else RedundantAxesMask()
            else:
                mask = {n: True for n in robot.redundant_names}
                if isinstance(spec.redundancy, Mapping):
                    mask.update(spec.redundancy)
            calls.append(ServiceCall("select_redundancy", (mask,)))
        for off in spec.offsets:
            T = _pose(off.xyz_mm, off.rotation)
            calls.append(
                ServiceCall("set_control_point_offset", (off.type, transform_to_hg_matrix(T)))
            )
            for arm in ARM_OF_TYPE[off.type]:
                belief.set_offset(arm, T)
        if spec.mode == Mode.CP:
            limits = {**default_limits, **spec.limits}
            argument: RedundantLimit | dict[str, tuple[float, float]] = (
                RedundantLimit.from_axes(limits)
                if idl
                else {n: (v.lower, v.upper) for n, v in limits.items()}
            )
            calls.append(ServiceCall("set_redundant_axes_limit", (argument,)))
        if spec.reset_original_frame:
            calls.append(ServiceCall("reset_original_frame"))
            belief.reset_frame()
        writes = _targets(spec, belief, layouts)
        phases.append(
            PlannedPhase(
                index=spec.index,
                name=spec.name,
                function=spec.function,
                type=spec.type,
                mode=spec.mode,
                hold_other_arm=spec.hold_other_arm,
                start_s=spec.start_s,
                duration_s=spec.duration_s,
                calls=tuple(calls),
                writes=tuple(writes),
                writes_delayed=bool(spec.offsets) or spec.reset_original_frame,
                spec=spec,
            )
        )
        expected.append(np.stack([belief.cp[a] for a in belief.arms]))
        frames.append(belief.o_in_odom.copy())
        offsets.append({a: T.copy() for a, T in belief.offset.items()})
    return Plan(scenario, tuple(phases), tuple(expected), tuple(frames), tuple(offsets))


def _implied_time(spec: PhaseSpec) -> float:
    times = [t.time_s for t in spec.hands.values()] + [t.time_s for t in spec.elbows.values()]
    if spec.vehicle is not None:
        times.append(spec.vehicle.time_s)
    if spec.waist is not None:
        times.append(spec.waist.time_s)
    return max(times) if times else spec.duration_s / 2


def _targets(
    spec: PhaseSpec, belief: _Belief, layouts: Mapping[str, PortLayout]
) -> list[tuple[str, tuple[float, ...]]]:
    writes: list[tuple[str, tuple[float, ...]]] = []
    implied = _implied_time(spec)
    if spec.mode in (Mode.CP, Mode.CP_AND_REDUNDANT):
        for arm in spec.arms:
            target = spec.hands.get(arm)
            time_s = implied
            if target is not None:
                time_s = target.time_s
                if target.reference == Reference.ABSOLUTE:
                    T = belief.cp[arm].copy()
                    if target.xyz_mm is not None:
                        T[:3, 3] = np.asarray(target.xyz_mm) * 1e-3
                    if target.rotation is not None:
                        T[:3, :3] = np.reshape(target.rotation, (3, 3))
                else:
                    ref = (
                        belief.cp[arm]
                        if target.reference == Reference.PREVIOUS
                        else belief.initial_cp(arm)
                    )
                    T = ref.copy()
                    if target.xyz_mm is not None:
                        T[:3, 3] += np.asarray(target.xyz_mm) * 1e-3
                    if target.rotation is not None:
                        T[:3, :3] = np.reshape(target.rotation, (3, 3)) @ ref[:3, :3]
                belief.cp[arm] = T
            port = _HAND_PORT[arm]
            pose = pose_to_final_target(layouts[port], belief.cp[arm], time_s)
            writes.append((port, tuple(float(v) for v in pose)))
    if spec.mode in (Mode.REDUNDANT, Mode.CP_AND_REDUNDANT):
        writes.append(_vehicle(spec, belief, layouts["plan_odv_out"], implied))
        for arm in spec.arms:
            elbow = spec.elbows.get(arm)
            if elbow is not None:
                belief.elbow[arm] = _axis_value(
                    elbow.value_deg, elbow.reference, belief.elbow[arm], belief.elbow_initial[arm]
                )
            port = _ELBOW_PORT[arm]
            time_s = elbow.time_s if elbow is not None else implied
            writes.append(
                (port, _final(layouts[port], {f"{arm}_elbow": belief.elbow[arm], "time": time_s}))
            )
        if spec.waist is not None:
            w = spec.waist
            belief.waist = _axis_value(w.value_deg, w.reference, belief.waist, belief.waist_initial)
        time_s = spec.waist.time_s if spec.waist is not None else implied
        waist = {**belief.dummies, "time": time_s}
        if belief.waist_axis is not None:
            waist[belief.waist_axis] = belief.waist
        writes.append(("plan_waist_out", _final(layouts["plan_waist_out"], waist)))
    order = {port: i for i, port in enumerate(TARGET_PORTS)}
    return sorted(writes, key=lambda w: order[w[0]])


def _axis_value(value: float, reference: Reference, previous: float, initial: float) -> float:
    if reference == Reference.ABSOLUTE:
        return value
    return (previous if reference == Reference.PREVIOUS else initial) + value


def _vehicle(
    spec: PhaseSpec, belief: _Belief, layout: PortLayout, implied: float
) -> tuple[str, tuple[float, ...]]:
    v = spec.vehicle
    time_s = implied
    if v is not None:
        time_s = v.time_s
        if v.reference == Reference.ABSOLUTE:
            base, add = belief.vehicle, False
        else:
            base = belief.vehicle if v.reference == Reference.PREVIOUS else belief.initial_vehicle()
            add = True
        given = (v.x_mm, v.y_mm, v.theta_deg)
        x, y, theta = (
            (b + g if add else g) if g is not None else b for b, g in zip(base, given, strict=True)
        )
        belief.vehicle = (x, y, theta)
    x, y, theta = belief.vehicle
    values = dict(zip(belief.base_names, (x, y, theta), strict=False))  # fixed: time only
    values["time"] = time_s
    return "plan_odv_out", _final(layout, values)
