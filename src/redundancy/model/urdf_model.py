"""The URDF of a robot, read by Pinocchio: its joint table and frames, and the full model with
the planar base axes added where the URDF has none.

The model layer needs the joints' kinds, limits and placements and the names of links and
frames (to check a robot file against its URDF); the kinematics layer needs the Pinocchio model.
Both come from one :func:`build_model`. Units are the URDF's: m, rad, m/s, rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

__all__ = ["AddedBase", "UrdfJoint", "UrdfModel", "build_model", "read_urdf"]

_UNIT_AXIS = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class AddedBase:
    """Planar base axes x, y (prismatic) and θ (continuous) added between the odometry frame
    and the URDF root, named ``names``; ``range`` [m] bounds x and y, ``max_speed`` [m/s] and
    ``max_yaw_rate`` [rad/s] are the joints' velocity limits."""

    names: tuple[str, str, str]
    range: float
    max_speed: float
    max_yaw_rate: float


@dataclass(frozen=True)
class UrdfJoint:
    """One moving joint of the model.

    ``type`` is ``revolute``, ``continuous`` or ``prismatic``; ``lower``/``upper`` are position
    limits (m or rad; ±inf for continuous joints), ``velocity`` the velocity limit (m/s or rad/s),
    ``parent`` the moving joint it is carried by (``universe`` at the root), ``placement`` the
    4 × 4 pose of the joint frame in the parent joint's frame and ``axis`` the unit axis in the
    joint frame."""

    name: str
    type: str
    parent: str
    placement: np.ndarray
    axis: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float

    @property
    def xyz(self) -> tuple[float, float, float]:
        t = self.placement[:3, 3]
        return (float(t[0]), float(t[1]), float(t[2]))


@dataclass(frozen=True)
class UrdfModel:
    """What a robot file is checked against: the moving joints (Pinocchio order), the frames
    (links, fixed joints, joints), and for each frame the moving joints that carry it."""

    path: Path
    joints: dict[str, UrdfJoint]
    frames: frozenset[str]
    supports: dict[str, tuple[str, ...]]  # frame → moving joints from the root to it

    def chain(self, frame: str) -> tuple[str, ...]:
        """The moving joints from the root to ``frame`` (its own joint last, for a joint)."""
        return self.supports[frame]


def _joint_kind(joint: pin.JointModel) -> tuple[str, tuple[float, float, float]]:
    name = joint.shortname().removeprefix("JointModel")
    if name in ("RevoluteUnaligned", "PrismaticUnaligned", "RevoluteUnboundedUnaligned"):
        a = np.asarray(joint.extract().axis, dtype=float)
        axis = (float(a[0]), float(a[1]), float(a[2]))
        kind = {"Rev": "revolute", "Pri": "prismatic"}[name[:3]]
        if name.startswith("RevoluteUnbounded"):
            kind = "continuous"
        return kind, axis
    if name[:-1] in ("R", "RUB", "P") and name[-1] in _UNIT_AXIS:
        kind = {"R": "revolute", "RUB": "continuous", "P": "prismatic"}[name[:-1]]
        return kind, _UNIT_AXIS[name[-1]]
    raise NotImplementedError(f"joint model {joint.shortname()} is not supported")


def _with_base(model: pin.Model, base: AddedBase) -> pin.Model:
    planar = pin.Model()
    inf = np.array([math.inf])
    reach = np.array([base.range])
    turn = np.array([1.01, 1.01])  # the (cos, sin) bounds Pinocchio gives a continuous joint
    parent = 0
    for name, joint, speed, lower, upper in (
        (base.names[0], pin.JointModelPX(), base.max_speed, -reach, reach),
        (base.names[1], pin.JointModelPY(), base.max_speed, -reach, reach),
        (base.names[2], pin.JointModelRUBZ(), base.max_yaw_rate, -turn, turn),
    ):
        parent = planar.addJoint(
            parent, joint, pin.SE3.Identity(), name, inf, np.array([speed]), lower, upper
        )
        planar.addJointFrame(parent, -1)
    frame = planar.addBodyFrame(f"{base.names[2]}_link", parent, pin.SE3.Identity(), -1)
    return pin.appendModel(planar, model, frame, pin.SE3.Identity())


def build_model(urdf: Path, base: AddedBase | None = None) -> pin.Model:
    """Pinocchio's model of the URDF at ``urdf``, with ``base`` added below its root."""
    model = pin.buildModelFromUrdf(str(urdf))
    return model if base is None else _with_base(model, base)


def read_urdf(urdf: Path, base: AddedBase | None = None) -> UrdfModel:
    """The joint table and frames of :func:`build_model` (``urdf``, ``base``)."""
    model = build_model(urdf, base)
    joints: dict[str, UrdfJoint] = {}
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nv != 1:
            raise NotImplementedError(
                f"{urdf}: joint {model.names[j]} ({joint.shortname()}) has {joint.nv} degrees "
                "of freedom; only one-degree joints are supported"
            )
        kind, axis = _joint_kind(joint)
        if kind == "continuous":
            lower, upper = -math.inf, math.inf
        else:
            lower = float(model.lowerPositionLimit[joint.idx_q])
            upper = float(model.upperPositionLimit[joint.idx_q])
        joints[model.names[j]] = UrdfJoint(
            name=model.names[j],
            type=kind,
            parent=model.names[model.parents[j]],
            placement=model.jointPlacements[j].homogeneous.copy(),
            axis=axis,
            lower=lower,
            upper=upper,
            velocity=float(model.velocityLimit[joint.idx_v]),
        )
    supports: dict[str, tuple[str, ...]] = {}
    for frame in model.frames:
        chain = [model.names[s] for s in model.supports[frame.parentJoint] if s > 0]
        supports.setdefault(frame.name, tuple(chain))
    return UrdfModel(path=urdf, joints=joints, frames=frozenset(supports), supports=supports)
