"""Port layouts built from a robot description: the building blocks of every port of the
specification.

* joint ports of the **virtual model** (:func:`virtual_layout`): one field per virtual slot,
  named and united as the description says (SmartPal5: 23 values, mm for vehicle x/y, degree
  elsewhere);
* joint ports of the **real model** (:func:`real_layout`): one field per real slot, rad / rad/s /
  rad/s² (m, m/s, m/s² for a prismatic joint);
* **hand poses** (:func:`hand_poses_layout`): for each arm of the description, in its order
  (right, left), x, y, z [mm] then the rotation matrix row-major [-], in the original frame O;
* **redundant axes** (:func:`redundant_layout`): the description's redundant axes (SmartPal5:
  vehicle x, y [mm], θ, waist rx, ry, rz, right elbow, left elbow [deg]), vehicle coordinates
  in O;
* **final targets** (:func:`final_pose_layout`, :func:`final_axes_layout`): a hand pose (x, y,
  z [mm], R row-major, ``time`` [s] — 13 values) or a group of redundant axes
  (:func:`redundant_groups`) and ``time``, the interpolation time from the current value to the
  target.

Every layout carries plausible bounds (``plausible.py``) in port units.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..description import RobotDescription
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

__all__ = [
    "IN",
    "OUT",
    "ROTATION_FIELDS",
    "TIME_BOUNDS",
    "final_axes_layout",
    "final_pose_layout",
    "hand_poses_layout",
    "real_layout",
    "redundant_groups",
    "redundant_layout",
    "virtual_layout",
]

IN, OUT = Direction.IN, Direction.OUT
TIME_BOUNDS: Bounds = (-MAX_TIME, MAX_TIME)
"""Plausible bounds of a ``time`` field [s]."""
ROTATION_FIELDS = ("R00", "R01", "R02", "R10", "R11", "R12", "R20", "R21", "R22")
"""Field suffixes of a row-major rotation matrix."""
_REAL_UNIT = {"revolute": Unit.RAD, "continuous": Unit.RAD, "prismatic": Unit.M}


def virtual_layout(
    robot: RobotDescription, port: str, direction: Direction, doc: str
) -> PortLayout:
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


def real_layout(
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


def hand_poses_layout(
    robot: RobotDescription, port: str, direction: Direction, doc: str
) -> PortLayout:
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


def redundant_layout(
    robot: RobotDescription, port: str, direction: Direction, doc: str
) -> PortLayout:
    fields = [(a.name, Unit(a.unit)) for a in robot.redundant]
    bounds = redundant_bounds(robot, [name for name, _ in fields])
    bounds = in_port_units(bounds, [u for _, u in fields])
    return PortLayout.of(port, direction, fields, doc=doc, bounds=bounds)


def final_pose_layout(
    robot: RobotDescription, port: str, direction: Direction, doc: str
) -> PortLayout:
    fields = [(axis, Unit.MM) for axis in "xyz"] + [(name, Unit.NONE) for name in ROTATION_FIELDS]
    fields.append(("time", Unit.S))
    bounds = in_port_units([*_pose_bounds(robot), TIME_BOUNDS], [u for _, u in fields])
    return PortLayout.of(
        port, direction, fields, poses=[PoseBlock("", 0, 3)], doc=doc, bounds=bounds
    )


def redundant_groups(robot: RobotDescription) -> dict[str, list[tuple[str, str]]]:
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


def final_axes_layout(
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
