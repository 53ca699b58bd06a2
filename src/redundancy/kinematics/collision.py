"""Self-collision distances of a robot at a configuration: the tables of the compiled kernels
(:mod:`.distance`) built once from the robot's collision geometry and the Pinocchio model, and
their results.

:class:`CollisionKinematics` follows the Model/Data pattern of :class:`~.kinematics.Kinematics`:
:meth:`CollisionKinematics.update` overwrites preallocated buffers from the joint placements and
the world joint Jacobian of a forward-kinematics pass (Pinocchio's ``data.oMi``/``data.J``, or
the compiled ``forward`` kernel's). Distances are SI (m) in the model's world frame (O for the
core); Jacobian rows are per unit rate of the active coordinates.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..model import RobotDescription
from ..model.collision import CAPSULE
from .distance import KIND_BOX, KIND_CAPSULE, collision_distances, distance_rows
from .pinocchio_model import PinocchioModel

__all__ = ["CollisionKinematics"]


class CollisionKinematics:
    """Distances and distance Jacobians of the robot's collision pairs.

    After :meth:`update`: ``distance[k]`` [m] of pair k (``robot.collision.pairs[k]``; exact
    below ``influence`` and for the closest pair, a lower bound ≥ ``influence`` elsewhere),
    ``closest`` (the index of the closest pair, −1 without pairs), ``n_rows`` rows of ``rows``
    (∂d/∂x of the pairs ``row_pair[:n_rows]`` closer than ``influence``)."""

    def __init__(
        self, robot: RobotDescription, pin_model: PinocchioModel, influence: float
    ) -> None:
        geometry = robot.collision
        model = pin_model.model
        self.robot = robot
        self.geometry = geometry
        self.influence = float(influence)
        cmap = pin_model.coordinates
        self._src, self._vidx, self._coef = cmap.source, cmap.v_index, cmap.coef
        ns, npairs = len(geometry.shapes), len(geometry.pairs)
        self.joint = np.zeros(ns, dtype=np.int64)
        self.local = np.zeros((ns, 4, 4))
        self.kind = np.zeros(ns, dtype=np.int64)
        self.param = np.zeros((ns, 3))
        self.bound = np.zeros(ns)
        self.support = np.zeros((ns, model.nv), dtype=np.int64)
        for s, shape in enumerate(geometry.shapes):
            frame = model.frames[model.getFrameId(shape.link)]
            self.joint[s] = frame.parentJoint
            self.local[s] = frame.placement.homogeneous @ shape.local
            if shape.kind == CAPSULE:
                self.kind[s] = KIND_CAPSULE
                self.param[s] = (shape.half_length, shape.radius, 0.0)
            else:
                self.kind[s] = KIND_BOX
                self.param[s] = shape.half_extents
            self.bound[s] = shape.bounding_radius
            for j in model.supports[frame.parentJoint]:
                if j > 0:
                    joint = model.joints[j]
                    self.support[s, joint.idx_v : joint.idx_v + joint.nv] = 1
        self.pairs = np.array(geometry.pairs, dtype=np.int64).reshape((npairs, 2))
        self.link_pairs = tuple(
            (geometry.shapes[a].link, geometry.shapes[b].link) for a, b in geometry.pairs
        )
        # results
        self.world = np.zeros((ns, 4, 4))
        self.distance = np.zeros(npairs)
        self.witness_a = np.zeros((npairs, 3))
        self.witness_b = np.zeros((npairs, 3))
        self.normal = np.zeros((npairs, 3))
        self.rows = np.zeros((npairs, cmap.n))
        self.row_pair = np.zeros(npairs, dtype=np.int64)
        # [smallest distance, closest pair, rows, rows that bound a step (set by the core)]
        self.result = np.array([np.inf, -1.0, 0.0, 0.0])

    @property
    def closest(self) -> int:
        """The index of the closest pair (−1 without pairs)."""
        return int(self.result[1])

    @property
    def n_rows(self) -> int:
        """How many pairs are closer than ``influence`` (the rows of ``rows``)."""
        return int(self.result[2])

    @property
    def n_pairs(self) -> int:
        return int(self.pairs.shape[0])

    TABLES = ("joint", "local", "kind", "param", "bound", "pairs", "support")
    """The attributes of the constant tables, in the compiled kernels' argument order."""

    def tables(self) -> tuple[np.ndarray, ...]:
        """The constant tables of the compiled kernels (:data:`TABLES`), in their order."""
        return tuple(getattr(self, attribute) for attribute in self.TABLES)

    BUFFERS = (
        "world",
        "distance",
        "witness_a",
        "witness_b",
        "normal",
        "rows",
        "row_pair",
        "result",
    )
    """The attributes of the result buffers, in the compiled cycle's order."""

    def update(self, oMi: np.ndarray, J: np.ndarray) -> None:
        """Distances from the joint placements ``oMi`` (nj × 4 × 4, world) and the rows from the
        world joint Jacobian ``J`` (6 × nv)."""
        closest = collision_distances(
            oMi, self.joint, self.local, self.kind, self.param, self.bound, self.pairs,
            self.influence, self.world, self.distance, self.witness_a, self.witness_b,
            self.normal,
        )  # fmt: skip
        self.result[0] = self.distance[closest] if closest >= 0 else np.inf
        self.result[1] = closest
        self.result[2] = distance_rows(
            J, self._src, self._vidx, self._coef, self.support, self.pairs, self.distance,
            self.witness_a, self.witness_b, self.normal, self.influence, self.rows,
            self.row_pair,
        )  # fmt: skip

    def update_pinocchio(self, data: pin.Data) -> None:
        """:meth:`update` from a Pinocchio ``data`` after ``computeJointJacobians``."""
        oMi = np.stack([M.homogeneous for M in data.oMi])
        self.update(oMi, np.asarray(data.J))

    @property
    def min_distance(self) -> float:
        """The smallest distance [m] (inf without pairs)."""
        return float(self.distance[self.closest]) if self.closest >= 0 else float("inf")

    @property
    def closest_pair(self) -> tuple[str, str] | None:
        """The links of the closest pair (None without pairs)."""
        return self.link_pairs[self.closest] if self.closest >= 0 else None
