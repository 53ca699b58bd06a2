"""The Pinocchio model of a robot description and the explicit coordinate map.

The solver works in the *active coordinates* ``x`` of the virtual model (vehicle x, y, θ, waist
pitch ry, the arm joints; SI units, see :attr:`RobotDescription.active`). Pinocchio works in its
configuration ``q`` (``nq``) and tangent ``v`` (``nv``). They differ in two ways, both explicit:

* a *continuous* joint (the vehicle's θ) has two configuration entries, (cos θ, sin θ), and one
  tangent entry, dθ;
* a *coupled* slot drives several joints (the SmartPal5 waist: lower = −ry/3, upper = 4·ry/3).

So ``q = config(x)`` is non-linear (cos/sin) and ``v = M x_dot`` is linear with the constant
tangent map ``M`` (``nv × n``). A Jacobian with respect to ``x`` is Pinocchio's one times ``M``.

Joints that no active coordinate drives (wheels, grippers, neck) are locked at the robot's home
pose (0 where it lists none) in a reduced model: they do not move any control point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model import RobotDescription

__all__ = ["CoordinateMap", "PinocchioModel", "build_pinocchio_model"]


@dataclass(frozen=True)
class CoordinateMap:
    """Active coordinates ``x`` (n) ↔ Pinocchio configuration ``q`` (nq) and tangent ``v`` (nv).

    ``q_index[i]``/``v_index[i]`` and ``coef[i]`` describe drive ``i``: joint configuration
    ``q[q_index[i]] = coef[i] * x[source[i]]`` (or, for a continuous joint flagged in
    ``continuous[i]``, ``q[q_index[i]:q_index[i]+2] = (cos, sin)`` of that angle)."""

    n: int
    nq: int
    nv: int
    source: np.ndarray  # (d,) int: active coordinate of each drive
    q_index: np.ndarray  # (d,) int
    v_index: np.ndarray  # (d,) int
    coef: np.ndarray  # (d,) float
    continuous: np.ndarray  # (d,) bool
    tangent: np.ndarray  # (nv, n) float: v = tangent @ x_dot

    def config(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write Pinocchio's configuration for active coordinates ``x`` (SI) into ``out`` (nq)."""
        angles = self.coef * x[self.source]
        for i in range(len(self.source)):
            k = self.q_index[i]
            if self.continuous[i]:
                out[k] = np.cos(angles[i])
                out[k + 1] = np.sin(angles[i])
            else:
                out[k] = angles[i]
        return out

    def active_from_config(self, q: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`config` for the drives that are the first of their coordinate."""
        x = np.zeros(self.n)
        seen: set[int] = set()
        for i in range(len(self.source)):
            s = int(self.source[i])
            if s in seen:
                continue
            seen.add(s)
            k = self.q_index[i]
            value = np.arctan2(q[k + 1], q[k]) if self.continuous[i] else q[k]
            x[s] = value / self.coef[i]
        return x


@dataclass(frozen=True)
class PinocchioModel:
    """The reduced Pinocchio model of the moving chain, with the ids the kinematics needs."""

    model: pin.Model
    coordinates: CoordinateMap
    trunk_joint: int  # Pinocchio joint id that carries the trunk frame
    trunk_placement: pin.SE3  # trunk frame in that joint's frame
    arm_names: tuple[str, ...]
    shoulder_joint: tuple[int, ...]
    elbow_joint: tuple[int, ...]
    wrist_joint: tuple[int, ...]
    hand_joint: tuple[int, ...]  # parent joint of each hand frame
    hand_placement: tuple[pin.SE3, ...]  # hand frame in its parent joint's frame
    hand_frame: tuple[int, ...]


def build_pinocchio_model(robot: RobotDescription) -> PinocchioModel:
    """Build the reduced Pinocchio model of ``robot`` and its coordinate map."""
    full = robot.build_model()
    driven = {joint for slot in robot.slots if slot.kind.is_active for joint, _ in slot.drives}
    lock = [full.getJointId(name) for name in full.names[1:] if name not in driven]
    model = pin.buildReducedModel(full, lock, robot.home_configuration(full))
    arms = list(robot.arms.values())
    if not all(a.has_swivel for a in arms):
        raise NotImplementedError(f"{robot.name}: an arm without a swivel is not supported yet")

    source, q_index, v_index, coef, continuous = [], [], [], [], []
    tangent = np.zeros((model.nv, robot.n_active))
    for k, slot_index in enumerate(robot.active):
        for joint_name, c in robot.slots[slot_index].drives:
            jid = model.getJointId(joint_name)
            joint = model.joints[jid]
            source.append(k)
            q_index.append(joint.idx_q)
            v_index.append(joint.idx_v)
            coef.append(c)
            continuous.append(joint.nq == 2 and joint.nv == 1)
            tangent[joint.idx_v, k] += c
    coordinates = CoordinateMap(
        n=robot.n_active,
        nq=model.nq,
        nv=model.nv,
        source=np.array(source, dtype=np.int64),
        q_index=np.array(q_index, dtype=np.int64),
        v_index=np.array(v_index, dtype=np.int64),
        coef=np.array(coef, dtype=float),
        continuous=np.array(continuous, dtype=bool),
        tangent=tangent,
    )
    if np.linalg.matrix_rank(tangent) != robot.n_active:
        raise ValueError(f"{robot.name}: the active coordinates do not drive independent joints")

    trunk = model.frames[model.getFrameId(robot.trunk_frame)]
    hands = [model.frames[model.getFrameId(arm.hand)] for arm in robot.arms.values()]
    return PinocchioModel(
        model=model,
        coordinates=coordinates,
        trunk_joint=int(trunk.parentJoint),
        trunk_placement=trunk.placement.copy(),
        arm_names=tuple(robot.arms),
        shoulder_joint=tuple(model.getJointId(str(a.shoulder)) for a in arms),
        elbow_joint=tuple(model.getJointId(str(a.elbow)) for a in arms),
        wrist_joint=tuple(model.getJointId(str(a.wrist)) for a in arms),
        hand_joint=tuple(int(h.parentJoint) for h in hands),
        hand_placement=tuple(h.placement.copy() for h in hands),
        hand_frame=tuple(model.getFrameId(a.hand) for a in robot.arms.values()),
    )
