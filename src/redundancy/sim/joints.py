"""The real model the simulator drives, taken from the robot description (never a table here).

:class:`SimJoints` lists the real-model joints in port order (``q_ref_in`` / ``q_cur_out`` of
the simulator, the description's ``real_slots``: a slot may drive several URDF joints, which
receive the same value and are measured as their mean — SmartPal5's gripper drives both thumbs),
the planar base's x, y, θ joints and where they are:

* a base with a drive (SmartPal5's omni wheels): the base joints are not in the real model; the
  simulator sets them from the odometry of the commanded wheels (``vehicle``);
* a base without a drive (TIAGo++, PR2, TIAGo Pro): the base joints are real slots, servoed
  like every other joint (a perfect base controller); ``vehicle`` is empty;
* a fixed base: no base joints at all.

``added_base`` is the robot file's added planar base (x, y, θ joints the URDF does not have),
which the MuJoCo model adds to the URDF's root body. SI units (m, rad).
"""

from __future__ import annotations

from dataclasses import dataclass

from redundancy.model import RobotDescription, load_robot
from redundancy.model.urdf_model import AddedBase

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
    """The real joints (port order) and the planar base of one robot.

    Attributes:
        real: the real model, in port order.
        vehicle: the base's x [m], y [m], θ [rad] joints when they are *not* real slots (a
            base with a drive: set from the wheel odometry); ``()`` otherwise.
        base: the base's x, y, θ joints wherever they are (``None`` for a fixed base): what
            :meth:`~redundancy.sim.Simulator.vehicle_pose` reads.
        added_base: the planar joints the MuJoCo model adds below the URDF's root (``None``
            when the URDF models its base, or for a fixed base).
        held: the other moving joints (in no port: fingers, grippers, casters) with their home
            values [rad, m]: the simulator holds them there (a servo in dynamic mode).
    """

    real: tuple[RealJoint, ...]
    vehicle: tuple[str, ...]
    base: tuple[str, str, str] | None = None
    added_base: AddedBase | None = None
    held: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        if len(self.vehicle) not in (0, 3):
            raise ValueError(f"vehicle: expected x, y, θ joints or none, got {self.vehicle}")

    @property
    def n_real(self) -> int:
        """Number of real-model joint values (23 for SmartPal5)."""
        return len(self.real)

    @property
    def driven(self) -> tuple[str, ...]:
        """The URDF joints that get a servo: those of the real joints in order, then the
        vehicle's (if it is not in the real model)."""
        return (*(j for real in self.real for j in real.urdf_joints), *self.vehicle)


def sim_joints(robot: RobotDescription | None = None) -> SimJoints:
    """The simulator's joints of ``robot`` (default: the default robot)."""
    robot = robot if robot is not None else load_robot()
    real = tuple(RealJoint(s.name, s.joints) for s in robot.real_slots)
    in_real = {j for r in real for j in r.urdf_joints}
    v = robot.vehicle
    base = (v.x, v.y, v.theta) if v is not None else None
    carried = [j in in_real for j in base or ()]
    if any(carried) and not all(carried):
        raise ValueError(
            f"{robot.name}: the real model has some of the base joints {base}, not all"
        )
    vehicle = base if base is not None and not any(carried) else ()
    driven = in_real | set(vehicle)
    held = tuple((j, robot.home.get(j, 0.0)) for j in robot.joints if j not in driven)
    return SimJoints(
        real=real,
        vehicle=vehicle,
        base=base,
        added_base=robot.added_base,
        held=held,
    )
