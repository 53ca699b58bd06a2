"""Plausible ranges of port values: what lies beyond them is bad input, not a measurement.

A finite value can still be absurd (a joint at 1e300°). Every field of every port gets a range,
derived from the robot description, outside which :func:`~.validation.validate` rejects the
value like a NaN. The ranges are wide — they refuse what no robot, sensor or planner can
produce, not what is merely unusual (a joint a little beyond its range, a target out of reach):

* a **bounded joint or axis** (arm, waist, neck, gripper; waist ry and the elbow angles on the
  redundant-axis ports): its range widened by one turn (:data:`TURN`) on both sides — a revolute
  joint with limits cannot be a whole turn beyond them;
* an **unbounded angle** (vehicle θ, the ODV wheels, the dummy axes): ±:data:`UNBOUNDED_ANGLE`;
* a **vehicle translation** in odometry (``q_cur_in`` x, y): the odometry range widened by
  :data:`DISTANCE_MARGIN` on both sides; in the original frame O (redundant-axis ports, the
  vehicle's final target) twice that bound, since O is itself a vehicle pose in odometry;
* a **control-point position** in O (``xyzR_*``, final hand targets): horizontal coordinates up
  to the vehicle's bound in O plus :data:`REACH`, height ±:data:`REACH` — farther than any reach;
* a **joint velocity** (``dq_*``): :data:`RATE_FACTOR` times the joint's velocity limit; a
  **joint acceleration** (``ddq_*``): ±:data:`MAX_ACCELERATION`;
* a **time** (interpolation times, the trigger's clock): ±:data:`MAX_TIME`;
* rotation-matrix elements, ``status_out``: unbounded here (the rotation check bounds the
  former; the latter is written by the core only).

Bounds are in port units, two arrays per layout (``PortLayout.lower`` / ``.upper``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..description import RobotDescription, SlotKind
from ..units import Unit

__all__ = [
    "DISTANCE_MARGIN",
    "MAX_ACCELERATION",
    "MAX_TIME",
    "RATE_FACTOR",
    "REACH",
    "TURN",
    "UNBOUNDED",
    "UNBOUNDED_ANGLE",
    "Bounds",
    "hand_bounds",
    "real_bounds",
    "redundant_bounds",
    "virtual_bounds",
]

TURN = 2.0 * math.pi  # rad: a bounded joint more than one turn beyond its range is absurd
UNBOUNDED_ANGLE = 1e6  # rad (≈ 160 000 turns; cos/sin still exact to 1e-10)
DISTANCE_MARGIN = 100.0  # m beyond the vehicle's odometry range
REACH = 10.0  # m: no control point is farther than this from the vehicle frame
RATE_FACTOR = 10.0  # a commanded joint velocity beyond 10× its limit is absurd
MAX_ACCELERATION = 1e4  # rad/s², m/s²
MAX_TIME = 1e9  # s (≈ 32 years)

Bounds = tuple[float, float]  # (lower, upper) in SI
UNBOUNDED: Bounds = (-math.inf, math.inf)


def _widened(lower: float, upper: float, margin: float, unbounded: float) -> Bounds:
    lo = lower - margin if math.isfinite(lower) else -unbounded
    hi = upper + margin if math.isfinite(upper) else unbounded
    return lo, hi


def _vehicle_reach(robot: RobotDescription) -> float:
    """The largest |x|, |y| [m] of the vehicle in odometry that is plausible."""
    lower, upper, _ = robot.slot_limits
    slots = robot.slots_of_kind(SlotKind.VEHICLE_X) + robot.slots_of_kind(SlotKind.VEHICLE_Y)
    reach = max((max(abs(float(lower[k])), abs(float(upper[k]))) for k in slots), default=0.0)
    return reach + DISTANCE_MARGIN  # a fixed base: 0 + the margin


def virtual_bounds(robot: RobotDescription) -> list[Bounds]:
    """One range per virtual slot (SI): odometry coordinates of the vehicle, joint angles."""
    lower, upper, _ = robot.slot_limits
    bounds = []
    for slot in robot.slots:
        lo, hi = float(lower[slot.index]), float(upper[slot.index])
        if slot.kind in (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y):
            bounds.append(_widened(lo, hi, DISTANCE_MARGIN, _vehicle_reach(robot)))
        else:
            bounds.append(_widened(lo, hi, TURN, UNBOUNDED_ANGLE))
    return bounds


def real_bounds(robot: RobotDescription, order: int) -> list[Bounds]:
    """One range per real slot (SI): positions (``order`` 0), velocities (1), accelerations."""
    bounds = []
    for slot in robot.real_slots:
        joints = [robot.joints[j] for j in slot.joints]
        if order == 2:
            bounds.append((-MAX_ACCELERATION, MAX_ACCELERATION))
        elif order == 1:
            rate = RATE_FACTOR * min(j.velocity for j in joints)
            bounds.append((-rate, rate) if math.isfinite(rate) else UNBOUNDED)
        else:
            lo, hi = max(j.lower for j in joints), min(j.upper for j in joints)
            prismatic = any(j.type == "prismatic" for j in joints)
            margin, unbounded = (DISTANCE_MARGIN, REACH) if prismatic else (TURN, UNBOUNDED_ANGLE)
            bounds.append(_widened(lo, hi, margin, unbounded))
    return bounds


def hand_bounds(robot: RobotDescription) -> list[Bounds]:
    """x, y, z of a control point in O (SI)."""
    horizontal = 2.0 * _vehicle_reach(robot) + REACH
    return [(-horizontal, horizontal), (-horizontal, horizontal), (-REACH, REACH)]


def redundant_bounds(robot: RobotDescription, names: Sequence[str]) -> list[Bounds]:
    """One range per redundant axis called ``names`` (SI; vehicle coordinates in O)."""
    lower, upper, _ = robot.slot_limits
    bounds = []
    for name in names:
        axis = robot.redundant[robot.redundant_index(name)]
        if axis.arm is not None:  # elbow angle ψ ∈ (−π, π]
            bounds.append((-math.pi - TURN, math.pi + TURN))
            continue
        assert axis.slot is not None
        kind = robot.slots[axis.slot].kind
        if kind in (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y):
            far = 2.0 * _vehicle_reach(robot)
            bounds.append((-far, far))
        else:
            lo, hi = float(lower[axis.slot]), float(upper[axis.slot])
            bounds.append(_widened(lo, hi, TURN, UNBOUNDED_ANGLE))
    return bounds


def in_port_units(bounds: Sequence[Bounds], units: Sequence[Unit]) -> list[Bounds]:
    """``bounds`` (SI) in the port units ``units``."""
    return [(lo * u.from_si, hi * u.from_si) for (lo, hi), u in zip(bounds, units, strict=True)]
