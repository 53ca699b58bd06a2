"""The layouts of every data port of the specification, grouped by component.

:func:`port_catalog` builds them from a robot description, so another dual-arm mobile
manipulator gets its own layouts from its own description:

* joint ports of the **virtual model** (``q_cur_in``/``q_ref_out`` of the redundancy module,
  ``q_arm_ref_in``/``q_cur_out`` of the controller): one field per virtual slot, named and united
  as the description says (SmartPal5: 23 values, mm for vehicle x/y, degree elsewhere);
* joint ports of the **real model** (controller ``q_cur_in``, ``q_ref_out``, ``dq_ref_out``,
  ``ddq_ref_out``; simulator ``q_ref_in``, ``dq_ref_in``, ``ddq_ref_in``, ``q_cur_out``): one
  field per real slot, rad / rad/s / rad/s² (m, m/s, m/s² for a prismatic joint);
* **hand poses** (``xyzR_*``): for each arm of the description, in its order (right, left),
  x, y, z [mm] then the rotation matrix row-major [-] — 24 values, in the original frame O;
* **redundant axes** (``redun_*``): the description's redundant axes (vehicle x, y [mm], θ,
  waist rx, ry, rz, right elbow, left elbow [deg]) — 8 values, vehicle coordinates in O;
* **final targets** of the trajectory module and the planner: a hand pose (x, y, z [mm], R
  row-major, ``time`` [s] — 13 values), the vehicle (x, y [mm], θ [deg], time), each elbow
  (angle [deg], time) and the waist (rx, ry, rz [deg], time); ``time`` is the interpolation
  time from the current value to the target;
* ``status_out``: ``converged`` [flag: 1.0 every controlled quantity within tolerance, else
  0.0] and ``condition`` [-: σmin/σmax of the Jacobian inverted in the cycle];
* ``plan_flag_out`` / ``flag_arm_in`` (the synchronisation trigger, defined here): one value,
  ``time`` [s], the trajectory module's clock (seconds since it was activated, on the execution
  context's clock) at the cycle it was written; the planner derives its scenario time from it.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from functools import cache
from types import MappingProxyType

from ..description import RobotDescription
from ..loader import load_robot
from ..units import Unit
from .layout import Direction, PortLayout, PoseBlock
from .plausible import (
    MAX_TIME,
    UNBOUNDED,
    Bounds,
    hand_bounds,
    in_port_units,
    real_bounds,
    redundant_bounds,
    virtual_bounds,
)

__all__ = ["Component", "PortCatalog", "build_port_catalog", "port_catalog"]

IN, OUT = Direction.IN, Direction.OUT
TIME_BOUNDS: Bounds = (-MAX_TIME, MAX_TIME)
ROTATION_FIELDS = ("R00", "R01", "R02", "R10", "R11", "R12", "R20", "R21", "R22")
_REAL_UNIT = {"revolute": Unit.RAD, "continuous": Unit.RAD, "prismatic": Unit.M}


class Component(StrEnum):
    """The components of the sample system (spec §2 and §5), by their component names."""

    CORE = "RedundancySolutionCore"
    CONTROLLER = "SmartPalController"
    SIMULATOR = "Simulator"
    TRAJECTORY = "TrajectoryCalculation"
    PLANNER = "Planner"


@dataclass(frozen=True)
class PortCatalog:
    """Every port layout of one robot's sample system, looked up by (component, port)."""

    robot: str
    components: Mapping[str, Mapping[str, PortLayout]]

    def layout(self, component: str, port: str) -> PortLayout:
        """The layout of ``port`` on ``component`` (KeyError listing what exists otherwise)."""
        ports = self.ports(component)
        try:
            return ports[port]
        except KeyError:
            raise KeyError(
                f"{component} has no data port {port!r}; ports: {sorted(ports)}"
            ) from None

    def __getitem__(self, key: tuple[str, str]) -> PortLayout:
        return self.layout(*key)

    def ports(self, component: str) -> Mapping[str, PortLayout]:
        """The data ports of ``component``, by name."""
        try:
            return self.components[component]
        except KeyError:
            known = sorted(self.components)
            raise KeyError(f"no component {component!r}; components: {known}") from None

    def __iter__(self) -> Iterator[tuple[str, PortLayout]]:
        """``(component, layout)`` for every port."""
        for component, ports in self.components.items():
            for layout in ports.values():
                yield component, layout

    def __len__(self) -> int:
        return sum(len(ports) for ports in self.components.values())


# ------------------------------------------------------------------------- building blocks
def _virtual(robot: RobotDescription, port: str, direction: Direction, doc: str) -> PortLayout:
    fields = [(slot.name, Unit(slot.unit)) for slot in robot.slots]
    bounds = in_port_units(virtual_bounds(robot), [u for _, u in fields])
    return PortLayout.of(port, direction, fields, doc=doc, bounds=bounds)


def _real_unit(robot: RobotDescription, slot_name: str, joints: Sequence[str]) -> Unit:
    units = {_REAL_UNIT.get(robot.joints[j].type) for j in joints}
    if len(units) != 1 or None in units:
        kinds = sorted(robot.joints[j].type for j in joints)
        raise ValueError(f"real slot {slot_name!r} mixes or lacks moving joints: {kinds}")
    (unit,) = units
    assert unit is not None
    return unit


def _real(
    robot: RobotDescription, port: str, direction: Direction, order: int, doc: str
) -> PortLayout:
    """Real-model joints; ``order`` 0 positions, 1 velocities, 2 accelerations."""
    fields = []
    for slot in robot.real_slots:
        unit = _real_unit(robot, slot.name, slot.joints)
        for _ in range(order):
            unit = unit.derivative()
        fields.append((slot.name, unit))
    bounds = in_port_units(real_bounds(robot, order), [u for _, u in fields])
    return PortLayout.of(port, direction, fields, doc=doc, bounds=bounds)


def _hand_poses(robot: RobotDescription, port: str, direction: Direction, doc: str) -> PortLayout:
    fields: list[tuple[str, Unit]] = []
    poses = []
    for arm in robot.arms:
        start = len(fields)
        fields += [(f"{arm}_{axis}", Unit.MM) for axis in "xyz"]
        fields += [(f"{arm}_{name}", Unit.NONE) for name in ROTATION_FIELDS]
        poses.append(PoseBlock(arm, position=start, rotation=start + 3))
    bounds = in_port_units(_pose_bounds(robot) * len(robot.arms), [u for _, u in fields])
    return PortLayout.of(port, direction, fields, poses=poses, doc=doc, bounds=bounds)


def _pose_bounds(robot: RobotDescription) -> list[Bounds]:
    """x, y, z and the nine rotation elements (bounded by the rotation check) of a pose, SI."""
    return [*hand_bounds(robot), *[UNBOUNDED] * len(ROTATION_FIELDS)]


def _redundant(robot: RobotDescription, port: str, direction: Direction, doc: str) -> PortLayout:
    fields = [(a.name, Unit(a.unit)) for a in robot.redundant]
    bounds = redundant_bounds(robot, [name for name, _ in fields])
    bounds = in_port_units(bounds, [u for _, u in fields])
    return PortLayout.of(port, direction, fields, doc=doc, bounds=bounds)


def _final_pose(robot: RobotDescription, port: str, direction: Direction, doc: str) -> PortLayout:
    fields = [(axis, Unit.MM) for axis in "xyz"] + [(name, Unit.NONE) for name in ROTATION_FIELDS]
    fields.append(("time", Unit.S))
    bounds = in_port_units([*_pose_bounds(robot), TIME_BOUNDS], [u for _, u in fields])
    return PortLayout.of(
        port, direction, fields, poses=[PoseBlock("", 0, 3)], doc=doc, bounds=bounds
    )


def _redundant_groups(robot: RobotDescription) -> dict[str, list[tuple[str, str]]]:
    """The redundant axes split into the final-target ports: "vehicle", "waist" (the axes of
    virtual slots that are not the vehicle) and one group per arm's elbow."""
    groups: dict[str, list[tuple[str, str]]] = {"vehicle": [], "waist": []}
    for axis in robot.redundant:
        if axis.arm is not None:
            groups.setdefault(f"{axis.arm}_elbow", []).append((axis.name, axis.unit))
        elif axis.slot is not None and robot.slots[axis.slot].kind.is_vehicle:
            groups["vehicle"].append((axis.name, axis.unit))
        else:
            groups["waist"].append((axis.name, axis.unit))
    return groups


def _final_axes(
    robot: RobotDescription,
    fields: Sequence[tuple[str, str]],
    port: str,
    direction: Direction,
    doc: str,
) -> PortLayout:
    pairs = [(name, Unit(unit)) for name, unit in fields] + [("time", Unit.S)]
    bounds = [*redundant_bounds(robot, [name for name, _ in fields]), TIME_BOUNDS]
    bounds = in_port_units(bounds, [u for _, u in pairs])
    return PortLayout.of(port, direction, pairs, doc=doc, bounds=bounds)


# ---------------------------------------------------------------------------- the catalog
def build_port_catalog(robot: RobotDescription) -> PortCatalog:
    """The layouts of every port of spec §2 and §5 for ``robot``."""
    virtual_doc = "virtual-model joints, slot order of the robot description"
    real_doc = "real-model joints, real-slot order of the robot description"
    hands_doc = "control-point poses in the original frame O, rotation row-major"
    redun_doc = "redundant axes; vehicle x, y, θ in the original frame O"
    final_hand = "final control-point target in O (rotation row-major) and interpolation time"
    final_odv = "vehicle final target in O, time"
    groups = _redundant_groups(robot)
    missing = {"right_elbow", "left_elbow"} - set(groups)
    if missing:
        raise ValueError(f"{robot.name}: the sample system needs redundant axes {sorted(missing)}")
    right, left = "right_elbow", "left_elbow"

    core = [
        _virtual(robot, "q_cur_in", IN, f"current {virtual_doc}"),
        _virtual(robot, "q_ref_out", OUT, f"target {virtual_doc}"),
        _hand_poses(robot, "xyzR_in", IN, f"target {hands_doc}"),
        _hand_poses(robot, "xyzR_out", OUT, f"current {hands_doc}"),
        _redundant(robot, "redun_ref_in", IN, f"target {redun_doc}"),
        _redundant(robot, "redun_cur_out", OUT, f"current {redun_doc}"),
        PortLayout.of(
            "status_out",
            OUT,
            [("converged", Unit.FLAG), ("condition", Unit.NONE)],
            doc="[0] 1.0 when every controlled quantity is within tolerance, else 0.0; "
            "[1] σmin/σmax of the Jacobian inverted in the cycle",
        ),
    ]
    controller = [
        _real(robot, "q_cur_in", IN, 0, f"current {real_doc}"),
        _virtual(robot, "q_arm_ref_in", IN, f"target {virtual_doc} (from q_ref_out)"),
        _real(robot, "q_ref_out", OUT, 0, f"target {real_doc}"),
        _real(robot, "dq_ref_out", OUT, 1, f"target velocities, {real_doc}"),
        _real(robot, "ddq_ref_out", OUT, 2, f"target accelerations, {real_doc}"),
        _virtual(robot, "q_cur_out", OUT, f"current {virtual_doc}"),
    ]
    simulator = [
        _real(robot, "q_ref_in", IN, 0, f"target {real_doc} (imposed in high-gain mode)"),
        _real(robot, "dq_ref_in", IN, 1, f"target velocities, {real_doc}"),
        _real(robot, "ddq_ref_in", IN, 2, f"target accelerations, {real_doc}"),
        _real(robot, "q_cur_out", OUT, 0, f"current {real_doc} of the simulated robot"),
    ]
    trigger = "the trajectory module's clock [s] at the cycle (synchronisation trigger)"
    trajectory = [
        _hand_poses(robot, "xyzR_cur_in", IN, f"current {hands_doc}"),
        _redundant(robot, "redun_cur_in", IN, f"current {redun_doc}"),
        _final_pose(robot, "xyzR_R_final_in", IN, f"right arm: {final_hand}"),
        _final_pose(robot, "xyzR_L_final_in", IN, f"left arm: {final_hand}"),
        _final_axes(robot, groups["vehicle"], "odv_final_in", IN, final_odv),
        _final_axes(robot, groups[right], "relbow_final_in", IN, "right elbow final target, time"),
        _final_axes(robot, groups[left], "lelbow_final_in", IN, "left elbow final target, time"),
        _final_axes(robot, groups["waist"], "waist_final_in", IN, "waist final target, time"),
        _hand_poses(robot, "xyzR_ref_out", OUT, f"target {hands_doc}"),
        _redundant(robot, "redun_ref_out", OUT, f"target {redun_doc}"),
        PortLayout.of("plan_flag_out", OUT, [("time", Unit.S)], doc=trigger, bounds=[TIME_BOUNDS]),
    ]
    planner = [
        PortLayout.of("flag_arm_in", IN, [("time", Unit.S)], doc=trigger, bounds=[TIME_BOUNDS]),
        _final_pose(robot, "plan_rarm_out", OUT, f"right arm: {final_hand}"),
        _final_pose(robot, "plan_larm_out", OUT, f"left arm: {final_hand}"),
        _final_axes(robot, groups["vehicle"], "plan_odv_out", OUT, final_odv),
        _final_axes(robot, groups[right], "plan_relbow_out", OUT, "right elbow final target, time"),
        _final_axes(robot, groups[left], "plan_lelbow_out", OUT, "left elbow final target, time"),
        _final_axes(robot, groups["waist"], "plan_waist_out", OUT, "waist final target, time"),
    ]
    table = {
        Component.CORE: core,
        Component.CONTROLLER: controller,
        Component.SIMULATOR: simulator,
        Component.TRAJECTORY: trajectory,
        Component.PLANNER: planner,
    }
    components = {
        str(name): MappingProxyType({layout.port: layout for layout in layouts})
        for name, layouts in table.items()
    }
    return PortCatalog(robot=robot.name, components=MappingProxyType(components))


@cache
def _default_catalog() -> PortCatalog:
    return build_port_catalog(load_robot())


def port_catalog(robot: RobotDescription | None = None) -> PortCatalog:
    """The port catalog of ``robot``; without one, of the bundled SmartPal5 (built once)."""
    return _default_catalog() if robot is None else build_port_catalog(robot)
