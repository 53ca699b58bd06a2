"""Kinematics of a dual-arm mobile manipulator: control points, Jacobians, swivel angles and
redundant coordinates, for one configuration of the virtual model.

The :class:`Kinematics` object follows Pinocchio's Model/Data pattern: it is built once per robot
and holds preallocated buffers that :meth:`Kinematics.update` overwrites in place (its results are
views; copy them to keep them across updates).

Frames and units: all results are SI (m, rad) in the model's world frame, which is the frame the
vehicle coordinates of the input are measured in. The core passes vehicle coordinates in the
original frame O (see :mod:`redundancy.kinematics.frames`), so the results are in O. Jacobians
are with respect to the active coordinates (``robot.active``: vehicle x, y, θ, waist ry — its
column includes the coupling −1/3, 4/3 of the two waist joints — and the arm joints); their rows
are [linear velocity; angular velocity] in world axes (Pinocchio's LOCAL_WORLD_ALIGNED).
"""

from __future__ import annotations

from operator import attrgetter

import numpy as np
import pinocchio as pin

from ..model import RobotDescription, load_robot
from .kernels import (
    JOINT_PRISMATIC,
    JOINT_REVOLUTE,
    REDUNDANT_ACTIVE,
    REDUNDANT_ELBOW,
    REDUNDANT_PASSIVE,
    assemble,
    config_from_active,
    forward,
    gather_placements,
)
from .pinocchio_model import PinocchioModel, build_pinocchio_model

__all__ = ["COMPILED_BUFFERS", "COMPILED_TABLES", "Kinematics"]

COMPILED_TABLES: tuple[tuple[str, str], ...] = (
    ("jparent", "_jparent"), ("jplacement", "_jplacement"), ("jtype", "_jtype"),
    ("jaxis", "_jaxis"), ("jsrc", "_jsrc"), ("jcoef", "_jcoef"), ("jv", "_jv"),
    ("joint_ids", "_joint_id_array"), ("support", "_support"),
    ("src", "pin.coordinates.source"), ("vidx", "pin.coordinates.v_index"),
    ("coef", "pin.coordinates.coef"), ("trunk_local", "_trunk_local"), ("down", "_down"),
    ("hand_local", "_hand_local"), ("offset", "_offset"), ("r_kind", "_r_kind"),
    ("r_index", "_r_index"), ("r_column", "_r_column"), ("active", "_active"),
)  # fmt: skip
"""The constant tables of the compiled kinematics, in the kernels' argument order: (the
kernels' name, the attribute of :class:`Kinematics` holding it; dotted for a nested one). The
one declaration of them: :meth:`Kinematics.compiled_tables` and the core's workspace
(``core/workspace.py``) derive from it."""

COMPILED_BUFFERS: tuple[tuple[str, str], ...] = (
    ("oMi", "_oMi"), ("Jc", "_Jc"), ("P", "_P"), ("cp", "control_point"),
    ("cpJ", "control_point_jacobian"), ("points", "points"), ("psi", "swivel"),
    ("psiJ", "swivel_jacobian"), ("psidef", "swivel_defined"), ("psimeas", "swivel_measure"),
    ("r", "redundant"), ("Jr", "redundant_jacobian"), ("J6", "_J6"), ("dS", "_dS"),
    ("dE", "_dE"), ("dW", "_dW"), ("dg", "_dg"),
)  # fmt: skip
"""The work and result buffers of the compiled kinematics, in the kernels' order: (the kernels'
name, the attribute of :class:`Kinematics`); declared once, as :data:`COMPILED_TABLES`."""


class Kinematics:
    """Control points, Jacobians, swivel angles ψ and redundant coordinates r(q) of a robot.

    Results after :meth:`update` (arm ``a``: 0 = first arm of the description, SmartPal5: right):

    * ``control_point[a]``: 4 × 4 pose of the control point (hand frame ∘ offset);
    * ``control_point_jacobian[a]``: 6 × n Jacobian of the control point;
    * ``points[a]``: 3 × 3, rows S (shoulder centre), E (elbow point), W (wrist centre) [m];
    * ``swivel[a]``: ψ [rad] (the last defined value where undefined, 0 before any);
      ``swivel_jacobian[a]`` (n,), zero where undefined; ``swivel_defined[a]``;
      ``swivel_measure[a]`` = (|a|, |b| [m]), how far the arm is from the undefined cases;
    * ``redundant`` (n_redundant,): r(q) in the order of ``redun_cur_out`` [m, rad];
      ``redundant_jacobian``: n_redundant × n.
    """

    def __init__(self, robot: RobotDescription | None = None) -> None:
        self.robot = robot if robot is not None else load_robot()
        self.pin: PinocchioModel = build_pinocchio_model(self.robot)
        self.model = self.pin.model
        self.data = self.model.createData()
        cmap = self.pin.coordinates
        self.n = cmap.n
        n_arms = len(self.pin.arm_names)
        self.n_arms = n_arms
        self._active = np.array(self.robot.active, dtype=np.int64)
        self._q = pin.neutral(self.model)
        # placements read from Pinocchio each update: trunk, then per arm S, E, W, hand joints
        self._joint_ids: list[int] = [self.pin.trunk_joint]
        for a in range(n_arms):
            self._joint_ids += [
                self.pin.shoulder_joint[a],
                self.pin.elbow_joint[a],
                self.pin.wrist_joint[a],
                self.pin.hand_joint[a],
            ]
        self._P = np.zeros((len(self._joint_ids), 4, 4))
        self._support = np.zeros((len(self._joint_ids), self.model.nv), dtype=np.bool_)
        for i, jid in enumerate(self._joint_ids):
            for sj in self.model.supports[jid]:
                if sj > 0:
                    joint = self.model.joints[sj]
                    self._support[i, joint.idx_v : joint.idx_v + joint.nv] = True
        self._trunk_local = self.pin.trunk_placement.homogeneous.copy()
        self._down = np.asarray(self.robot.trunk_down, dtype=float)
        self._hand_local = np.stack([p.homogeneous for p in self.pin.hand_placement])
        self._offset = np.stack([np.eye(4) for _ in range(n_arms)])
        kinds, index, column = [], [], []
        arm_names = list(self.pin.arm_names)
        for axis in self.robot.redundant:
            if axis.arm is not None:
                kinds.append(REDUNDANT_ELBOW)
                index.append(arm_names.index(axis.arm))
                column.append(-1)
            elif axis.slot is not None and axis.slot in self.robot.active:
                kinds.append(REDUNDANT_ACTIVE)
                index.append(axis.slot)
                column.append(self.robot.active.index(axis.slot))
            else:
                kinds.append(REDUNDANT_PASSIVE)
                index.append(int(axis.slot) if axis.slot is not None else 0)
                column.append(-1)
        self._r_kind = np.array(kinds, dtype=np.int64)
        self._r_index = np.array(index, dtype=np.int64)
        self._r_column = np.array(column, dtype=np.int64)
        # results
        n_r = self.robot.n_redundant
        self.control_point = np.zeros((n_arms, 4, 4))
        self.control_point_jacobian = np.zeros((n_arms, 6, self.n))
        self.points = np.zeros((n_arms, 3, 3))
        self.swivel = np.zeros(n_arms)
        self.swivel_jacobian = np.zeros((n_arms, self.n))
        self.swivel_defined = np.zeros(n_arms, dtype=np.bool_)
        self.swivel_measure = np.zeros((n_arms, 2))
        self.redundant = np.zeros(n_r)
        self.redundant_jacobian = np.zeros((n_r, self.n))
        self._build_joint_table()
        # scratch
        self._J6 = np.zeros((6, self.n))
        self._dS = np.zeros((3, self.n))
        self._dE = np.zeros((3, self.n))
        self._dW = np.zeros((3, self.n))
        self._dg = np.zeros((3, self.n))

    def _build_joint_table(self) -> None:
        """The joint table of the compiled forward kinematics (:meth:`update_compiled`), read
        from the Pinocchio model: parent, placement, type, axis and driving coordinate of each
        joint. Supported joints: Pinocchio's prismatic and revolute joints (aligned, unaligned
        and unbounded) with one degree of freedom."""
        m = self.model
        nj = m.njoints
        self._jparent = np.array(list(m.parents), dtype=np.int64)
        self._jplacement = np.stack([m.jointPlacements[j].homogeneous for j in range(nj)])
        self._jtype = np.zeros(nj, dtype=np.int64)
        self._jaxis = np.zeros((nj, 3))
        self._jsrc = np.zeros(nj, dtype=np.int64)
        self._jcoef = np.zeros(nj)
        self._jv = np.zeros(nj, dtype=np.int64)
        unit = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
        for j in range(1, nj):
            joint = m.joints[j]
            name = joint.shortname().removeprefix("JointModel")
            if name in ("RevoluteUnaligned", "PrismaticUnaligned"):
                self._jaxis[j] = joint.extract().axis
                self._jtype[j] = JOINT_REVOLUTE if name[0] == "R" else JOINT_PRISMATIC
            elif name[:-1] in ("R", "RUB", "P") and name[-1] in unit:
                self._jaxis[j] = unit[name[-1]]
                self._jtype[j] = JOINT_PRISMATIC if name[0] == "P" else JOINT_REVOLUTE
            else:
                raise NotImplementedError(f"joint {m.names[j]}: {joint.shortname()} unsupported")
            self._jv[j] = joint.idx_v
        cmap = self.pin.coordinates
        for i in range(len(cmap.source)):
            jid = next(j for j in range(1, nj) if m.joints[j].idx_v == cmap.v_index[i])
            self._jsrc[jid] = cmap.source[i]
            self._jcoef[jid] = cmap.coef[i]
        self._joint_id_array = np.array(self._joint_ids, dtype=np.int64)
        self._oMi = np.zeros((nj, 4, 4))
        self._Jc = np.zeros((6, m.nv))

    def compiled_tables(self) -> tuple[np.ndarray, ...]:
        """The constant tables of the compiled kinematics (for kernels that call it), in the
        order of :data:`COMPILED_TABLES`; the offsets array is shared, so :meth:`set_offset`
        reaches them."""
        return tuple(attrgetter(attribute)(self) for _, attribute in COMPILED_TABLES)

    def compiled_buffers(self) -> tuple[np.ndarray, ...]:
        """This object's work and result buffers, in the order of :data:`COMPILED_BUFFERS`."""
        return tuple(getattr(self, attribute) for _, attribute in COMPILED_BUFFERS)

    # ------------------------------------------------------------------------ settings
    @property
    def arm_names(self) -> tuple[str, ...]:
        return self.pin.arm_names

    def set_offset(self, arm: int, offset: np.ndarray) -> None:
        """Set the control-point offset of ``arm``: 4 × 4 rigid transform in the hand frame [m]."""
        self._offset[arm] = offset

    def offset(self, arm: int) -> np.ndarray:
        return np.array(self._offset[arm])

    def reset_swivel_memory(self) -> None:
        """Forget the last defined swivel angles (they restart at 0)."""
        self.swivel[:] = 0.0

    # ------------------------------------------------------------------------- update
    def configuration(self, q_virtual: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (nq) of a virtual-model vector (SI, all slots); a copy."""
        cmap = self.pin.coordinates
        q: np.ndarray = np.array(pin.neutral(self.model))
        config_from_active(
            q_virtual, self._active, cmap.source, cmap.q_index, cmap.coef, cmap.continuous, q
        )
        return q

    def update(self, q_virtual: np.ndarray) -> None:
        """Compute every result for the virtual-model vector ``q_virtual`` (all slots, SI),
        with Pinocchio's forward kinematics and joint Jacobians."""
        cmap = self.pin.coordinates
        q = self._q
        config_from_active(
            q_virtual, self._active, cmap.source, cmap.q_index, cmap.coef, cmap.continuous, q
        )
        pin.computeJointJacobians(self.model, self.data, q)
        oMi = self.data.oMi
        P = self._P
        for i, jid in enumerate(self._joint_ids):
            P[i] = oMi[jid].homogeneous
        self._assemble(self.data.J, q_virtual)

    def update_compiled(self, q_virtual: np.ndarray) -> None:
        """:meth:`update` with the compiled forward kinematics (:func:`kernels.forward`), which
        reproduces Pinocchio's for this model (tested to 1e-12); about twice as fast."""
        forward(
            q_virtual,
            self._active,
            self._jparent,
            self._jplacement,
            self._jtype,
            self._jaxis,
            self._jsrc,
            self._jcoef,
            self._jv,
            self._oMi,
            self._Jc,
        )
        gather_placements(self._oMi, self._joint_id_array, self._P)
        self._assemble(self._Jc, q_virtual)

    def _assemble(self, J: np.ndarray, q_virtual: np.ndarray) -> None:
        cmap = self.pin.coordinates
        assemble(
            J,
            self._P,
            self._support,
            cmap.source,
            cmap.v_index,
            cmap.coef,
            self._trunk_local,
            self._down,
            self._hand_local,
            self._offset,
            q_virtual,
            self._r_kind,
            self._r_index,
            self._r_column,
            self.control_point,
            self.control_point_jacobian,
            self.points,
            self.swivel,
            self.swivel_jacobian,
            self.swivel_defined,
            self.swivel_measure,
            self.redundant,
            self.redundant_jacobian,
            self._J6,
            self._dS,
            self._dE,
            self._dW,
            self._dg,
        )
