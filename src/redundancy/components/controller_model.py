"""The pure core of the SmartPal controller: the real ↔ virtual model conversion.

No ports and no port units: the *virtual model* is a vector in SI (m for vehicle x, y; rad
elsewhere), in the slot order of the robot description (the controller's ``q_arm_ref_in`` /
``q_cur_out`` after ``to_si``); the *real model* is the vector of the real slots (rad), as on
the controller's ``q_cur_in`` / ``q_ref_out``.

* :class:`JointMap` — the linear part, from the description's ``drives`` coefficients
  (``joint = coefficient · slot``): virtual → real sets every driven real joint; real →
  virtual reads a slot back as ``Σ joints / Σ coefficients`` (for the SmartPal5 waist, whose
  two axes are parallel, the net pitch ``ry = lower + upper``; exact when the joints follow the
  coupling ``lower = −ry/3``, ``upper = 4·ry/3``). Dummies (waist rx, rz, neck J3) read 0;
  the vehicle slots are not in the map (see below).
* a base without a drive (the robot file describes none: TIAGo++, PR2, TIAGo Pro): its x, y,
  θ are real slots (m, rad) and map one to one, like any joint; no odometry, no wheels.
* a base with a drive (SmartPal5's omni wheels,
  :class:`~redundancy.kinematics.omni_drive.OmniDrive`): the current pose is the
  odometry integrated from the wheel-angle increments of successive measurements
  (:class:`Odometry`); a target pose is turned into wheel-angle targets by chaining
  :meth:`~redundancy.kinematics.omni_drive.OmniDrive.wheel_increments` from the previous
  commanded pose and wheel targets (:class:`WheelTargets`), so that with the wheels where they
  were told to be the odometry reads back the target exactly.
* :class:`ControllerCore` — one controller: odometry, hold, command, and the target velocities
  and accelerations by finite differences.

Frames: vehicle x, y, θ are the vehicle frame in the odometry frame (x, y [m], θ [rad],
unwrapped). Wheel angles are continuous (unwrapped) joint angles [rad].
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray, IndexArray

from ..kinematics.omni_drive import OmniDrive
from ..model.description import RobotDescription, SlotKind

__all__ = [
    "ControllerCore",
    "ControllerOutput",
    "FiniteDifference",
    "JointMap",
    "Odometry",
    "WheelTargets",
    "drive_of",
]


_VEHICLE_KINDS = (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y, SlotKind.VEHICLE_THETA)


def drive_of(robot: RobotDescription) -> OmniDrive | None:
    """The wheel drive the controller integrates (``None``: a fixed base, or a base the robot
    file gives no drive, whose x, y, θ are then real slots)."""
    vehicle = robot.vehicle
    if vehicle is None or not vehicle.wheels:
        return None
    return OmniDrive.from_robot(robot)


class JointMap:
    """The linear real ↔ virtual map of every joint that is not the vehicle (immutable).

    Attributes:
        to_real: shape ``(n_real, n_virtual)``: ``q_real[mapped] = (to_real @ q_virtual)``.
        to_virtual: shape ``(n_virtual, n_real)``: ``q_virtual = to_virtual @ q_real`` (zero
            rows for the vehicle slots and the dummies).
        mapped: real slots driven by a virtual slot (arms, waist, neck; the base without a
            drive).
        vehicle: the virtual slots of vehicle x, y, θ (in that order; none for a fixed base).
        wheels: the real slots of the drive wheels, in the drive's wheel order (none without
            a drive).
        odometry: the vehicle comes from the wheels (a drive), not from real slots.
        free: real slots that no virtual slot drives and that are not wheels (the gripper).
    """

    def __init__(self, robot: RobotDescription, drive: OmniDrive | None) -> None:
        real_of_joint: dict[str, int] = {}
        for real_slot in robot.real_slots:
            for joint in real_slot.joints:
                real_of_joint[joint] = real_slot.index
        n_real, n_virtual = robot.n_real, robot.n_slots
        to_real = np.zeros((n_real, n_virtual))
        to_virtual = np.zeros((n_virtual, n_real))
        driven_by: dict[int, str] = {}
        for slot in robot.slots:
            if (slot.kind in _VEHICLE_KINDS and drive is not None) or not slot.drives:
                continue
            total = sum(coefficient for _, coefficient in slot.drives)
            if total == 0.0:
                raise ValueError(f"slot {slot.name}: its coefficients sum to 0; cannot read back")
            for joint, coefficient in slot.drives:
                if joint not in real_of_joint:
                    raise ValueError(f"slot {slot.name} drives {joint}, which no real slot has")
                real = real_of_joint[joint]
                if driven_by.setdefault(real, slot.name) != slot.name:
                    raise ValueError(
                        f"real slot {robot.real_slots[real].name} is driven by both "
                        f"{driven_by[real]} and {slot.name}"
                    )
                to_real[real, slot.index] = coefficient
                to_virtual[slot.index, real] = 1.0 / total
        vehicle = []
        if robot.vehicle is not None:
            for kind in _VEHICLE_KINDS:
                (index,) = robot.slots_of_kind(kind)
                vehicle.append(index)
        wheels = []
        for joint in drive.wheel_joints if drive is not None else ():
            if joint not in real_of_joint:
                raise ValueError(f"wheel {joint} is not in the real model")
            wheels.append(real_of_joint[joint])
        self.mapped: IndexArray = np.array(sorted(driven_by), dtype=np.intp)
        self.vehicle: IndexArray = np.array(vehicle, dtype=np.intp)
        self.wheels: IndexArray = np.array(wheels, dtype=np.intp)
        taken = set(driven_by) | set(wheels)
        self.free: IndexArray = np.array(
            [i for i in range(n_real) if i not in taken], dtype=np.intp
        )
        self.to_real: FloatArray = to_real[self.mapped]
        self.to_virtual: FloatArray = to_virtual
        for array in (self.mapped, self.vehicle, self.wheels, self.free):
            array.setflags(write=False)
        self.to_real.setflags(write=False)
        self.to_virtual.setflags(write=False)
        self.n_real = n_real
        self.n_virtual = n_virtual
        self.odometry = drive is not None

    def virtual_of(self, q_real: FloatArray, vehicle_pose: npt.ArrayLike) -> FloatArray:
        """The virtual model (SI) of the real joints ``q_real`` [rad] with the vehicle at
        ``vehicle_pose`` (x, y [m], θ [rad]; used with a drive only: without one the base is
        read from ``q_real``); dummies are 0."""
        q_virtual: FloatArray = self.to_virtual @ q_real
        if self.odometry:
            q_virtual[self.vehicle] = np.asarray(vehicle_pose, dtype=np.float64)
        return q_virtual

    def real_of(self, q_virtual: FloatArray, out: FloatArray) -> FloatArray:
        """Set the mapped real joints of ``out`` [rad] from the virtual model ``q_virtual``
        (SI); the wheels and the free slots of ``out`` are left as they are. Returns ``out``."""
        out[self.mapped] = self.to_real @ q_virtual
        return out


class _WheelsAtPose:
    """A vehicle pose (x, y [m], θ [rad]) and the wheel angles [rad] that go with it."""

    def __init__(self, drive: OmniDrive, pose: npt.ArrayLike, wheel_angles: npt.ArrayLike) -> None:
        self.drive = drive
        self.pose: FloatArray = np.array(pose, dtype=np.float64)
        self.wheel_angles: FloatArray = np.array(wheel_angles, dtype=np.float64)


class Odometry(_WheelsAtPose):
    """The vehicle pose integrated from successive wheel angles (midpoint rule), starting at
    the pose and wheel angles it is made with."""

    def update(self, wheel_angles: npt.ArrayLike) -> FloatArray:
        """Integrate the increments since the last wheel angles; the new pose (a copy)."""
        angles = np.array(wheel_angles, dtype=np.float64)
        x, y, theta = self.pose.tolist()  # ``drive.integrate`` of the pose, in floats
        self.pose = np.array(self.drive.step_pose(x, y, theta, angles - self.wheel_angles))
        self.wheel_angles = angles
        return self.pose.copy()


class WheelTargets(_WheelsAtPose):
    """Wheel-angle targets of a sequence of target poses, chained from an anchor (made with:
    the wheels at ``wheel_angles`` [rad] put the vehicle at ``pose``)."""

    def update(self, target_pose: npt.ArrayLike) -> FloatArray:
        """Wheel angles [rad] that take the vehicle from the previous target pose to
        ``target_pose`` (x, y [m], θ [rad]) in one step (a copy)."""
        pose = np.array(target_pose, dtype=np.float64)
        self.wheel_angles = self.wheel_angles + self.drive.wheel_increments(self.pose, pose)
        self.pose = pose
        return self.wheel_angles.copy()


class FiniteDifference:
    """Velocities and accelerations of a sequence of targets by backward differences; zero
    until there are enough samples (velocity from the 2nd sample, acceleration from the 2nd
    velocity, the first velocity counting from rest)."""

    def __init__(self, n: int) -> None:
        self.n = n
        self._last: FloatArray | None = None
        self._last_rate = np.zeros(n)

    def reset(self) -> None:
        self._last = None
        self._last_rate = np.zeros(self.n)

    def update(self, q: FloatArray, dt: float | None) -> tuple[FloatArray, FloatArray]:
        """``(q̇, q̈)`` of the new target ``q`` reached ``dt`` seconds after the previous one
        (``None`` or the first sample: zeros)."""
        if self._last is None or dt is None:
            self._last = q.copy()
            self._last_rate = np.zeros(self.n)
            return np.zeros(self.n), np.zeros(self.n)
        rate = (q - self._last) / dt
        acceleration = (rate - self._last_rate) / dt
        self._last = q.copy()
        self._last_rate = rate
        return rate, acceleration


class ControllerOutput:
    """One cycle's targets of the real model: ``q`` [rad], ``dq`` [rad/s], ``ddq`` [rad/s²]."""

    __slots__ = ("ddq", "dq", "q")

    def __init__(self, q: FloatArray, dq: FloatArray, ddq: FloatArray) -> None:
        self.q = q
        self.dq = dq
        self.ddq = ddq


class ControllerCore:
    """The controller's state and cycle, in SI (see the module documentation).

    1. :meth:`measure` (every new, valid ``q_cur_in``): the first call starts the odometry at
       ``initial_pose`` and latches the real joints as the *hold* command; each call returns
       the current virtual model.
    2. :meth:`command` (every cycle once measured): the real targets of the newest valid
       virtual target (kept while no new one comes), or the hold before the first one; the
       finite-difference rates.

    Args:
        robot: the robot description.
        initial_pose: the odometry's start (x, y [m], θ [rad]).
        free_targets: targets [rad] of free real slots (not driven by a virtual slot, not
            wheels: the gripper), by real index. After the first command a free slot moves to
            its target at no more than its velocity limit; a free slot without a target holds
            its latched value.
    """

    def __init__(
        self,
        robot: RobotDescription,
        initial_pose: npt.ArrayLike = (0.0, 0.0, 0.0),
        free_targets: Mapping[int, float] | None = None,
    ) -> None:
        self.robot = robot
        self.drive = drive_of(robot)
        self.map = JointMap(robot, self.drive)
        self.initial_pose: FloatArray = np.array(initial_pose, dtype=np.float64)
        if self.initial_pose.shape != (3,) or not np.isfinite(self.initial_pose).all():
            raise ValueError(f"initial_pose: expected 3 finite numbers, got {initial_pose!r}")
        targets = dict(free_targets or {})
        unknown = set(targets) - set(self.map.free.tolist())
        if unknown:
            raise ValueError(f"free_targets: real slots {sorted(unknown)} are not free slots")
        self.free_targets = targets
        self.free_speed: dict[int, float] = {
            i: min(robot.joints[j].velocity for j in robot.real_slots[i].joints) for i in targets
        }
        self.reset()

    def reset(self) -> None:
        """Forget everything: the next :meth:`measure` starts afresh."""
        self.odometry: Odometry | None = None
        self.wheel_targets: WheelTargets | None = None
        self.hold: FloatArray | None = None
        self.target: FloatArray | None = None
        self.commanded = False
        self.differences = FiniteDifference(self.map.n_real)

    @property
    def started(self) -> bool:
        """Whether a measurement has arrived (there is something to command)."""
        return self.hold is not None

    def measure(self, q_real: npt.ArrayLike) -> FloatArray:
        """Take a measurement of the real joints [rad]; the current virtual model (SI)."""
        q = np.array(q_real, dtype=np.float64)
        if self.drive is None:  # the base (if any) is in the real joints
            if self.hold is None:
                self.hold = q.copy()
            return self.map.virtual_of(q, self.initial_pose)
        wheels = q[self.map.wheels]
        if self.odometry is None:
            self.odometry = Odometry(self.drive, self.initial_pose, wheels)
            self.wheel_targets = WheelTargets(self.drive, self.initial_pose, wheels)
            self.hold = q.copy()
            pose = self.odometry.pose.copy()
        else:
            pose = self.odometry.update(wheels)
        return self.map.virtual_of(q, pose)

    def command(self, q_virtual: npt.ArrayLike | None, dt: float | None) -> ControllerOutput:
        """The real targets for this cycle.

        Args:
            q_virtual: a new valid virtual target (SI), or ``None`` when there is none this
                cycle: the last target is kept (before the first, the latched hold).
            dt: seconds since the previous command (``None`` on the first one: zero rates).

        Raises:
            RuntimeError: before the first :meth:`measure`.
        """
        if self.hold is None:
            raise RuntimeError("no measurement yet: nothing to command")
        if q_virtual is None and not self.commanded:
            q = self.hold.copy()
        else:
            previous = self.hold if self.target is None else self.target
            q = previous.copy()
            if q_virtual is not None:
                virtual = np.asarray(q_virtual, dtype=np.float64)
                self.map.real_of(virtual, q)
                if self.wheel_targets is not None:
                    q[self.map.wheels] = self.wheel_targets.update(virtual[self.map.vehicle])
                self.commanded = True
            for index, goal in self.free_targets.items():
                step = self.free_speed[index] * (dt if dt is not None else 0.0)
                q[index] = previous[index] + min(max(goal - previous[index], -step), step)
        self.target = q
        dq, ddq = self.differences.update(q, dt)
        return ControllerOutput(q.copy(), dq, ddq)
