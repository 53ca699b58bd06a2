"""The real model the simulator drives, taken from the robot description (never a table here).

:class:`SimJoints` lists the real-model joints in port order (``q_ref_in`` / ``q_cur_out`` of
the simulator, the description's ``real_slots``: a slot may drive several URDF joints, which
receive the same value and are measured as their mean — SmartPal5's gripper drives both thumbs)
and the planar vehicle's x, y, θ joints. SI units (m, rad).
"""

from __future__ import annotations

from dataclasses import dataclass

from redundancy.model import RobotDescription, load_robot

__all__ = ["RealJoint", "SimJoints", "sim_joints"]


@dataclass(frozen=True)
class RealJoint:
    """One entry of the real model.

    Attributes:
        name: the real-model slot name (what ``Simulator.joint_names`` reports).
        urdf_joints: the URDF joints this real joint drives; each receives the same value (rad).
            When measured, the real value is the mean of these joints.
    """

    name: str
    urdf_joints: tuple[str, ...]


@dataclass(frozen=True)
class SimJoints:
    """The real joints (port order) and the vehicle's planar joints (x [m], y [m], θ [rad] in
    the odometry frame) of one robot."""

    real: tuple[RealJoint, ...]
    vehicle: tuple[str, str, str]

    @property
    def n_real(self) -> int:
        """Number of real-model joint values (23 for SmartPal5)."""
        return len(self.real)

    @property
    def driven(self) -> tuple[str, ...]:
        """The URDF joints that get a servo: those of the real joints in order, then the
        vehicle."""
        return (*(j for real in self.real for j in real.urdf_joints), *self.vehicle)


def sim_joints(robot: RobotDescription | None = None) -> SimJoints:
    """The simulator's joints of ``robot`` (default: the default robot)."""
    robot = robot if robot is not None else load_robot()
    if robot.vehicle is None:
        raise NotImplementedError(f"{robot.name}: the simulator needs a planar vehicle")
    v = robot.vehicle
    return SimJoints(
        real=tuple(RealJoint(s.name, s.joints) for s in robot.real_slots),
        vehicle=(v.x, v.y, v.theta),
    )
