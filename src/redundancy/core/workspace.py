"""One float64 and one int64 array holding every array of the compiled cycle.

A numba call checks the type of every array argument, a cost per argument (docs/benchmarks.md);
the compiled cycle uses about ninety arrays. The :class:`Workspace` packs them into two arrays
plus a layout table, and the objects that own them (the core, its kinematics) keep *views* into
the packs, so a service call that changes an array is seen by the next cycle, and the cycle's
results are seen by Python.
Boolean arrays are stored as int64 (0/1).

The order of :data:`FIELDS` is the kernel's: :mod:`redundancy.core.compiled` reads field ``k`` as
row ``k`` of the layout table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FIELDS", "Workspace"]

KINEMATIC_TABLES = (
    "jparent", "jplacement", "jtype", "jaxis", "jsrc", "jcoef", "jv", "joint_ids", "support",
    "src", "vidx", "coef", "trunk_local", "down", "hand_local", "offset", "r_kind", "r_index",
    "r_column", "active",
)  # fmt: skip
KINEMATIC_BUFFERS = (
    "oMi", "Jc", "P", "cp", "cpJ", "points", "psi", "psiJ", "psidef", "psimeas", "r", "Jr",
    "J6", "dS", "dE", "dW", "dg",
)  # fmt: skip
STATE = (
    "frame", "held_pose", "held_swivel", "latch", "redun_ref", "redun_init", "prev_q", "has_prev",
    "escape_arm", "escape_goal", "escape_gain",
)  # fmt: skip
PLAN = (
    "free", "lower", "upper", "arm_role", "elbow_task", "elbow_redun", "coord_cols",
    "coord_redun", "coord_tol", "sw_on", "sw_lo", "sw_hi",
)  # fmt: skip
PARAMETERS = (
    "to_si", "vehicle_slots", "vehicle_cols", "redundant_to_si", "model_lower", "model_upper",
    "weights", "max_step", "scalars", "iscalars", "slot_lower", "slot_upper", "slot_step",
    "input_lower", "input_upper",
)  # fmt: skip
COLLISION = (
    "col_joint", "col_local", "col_kind", "col_param", "col_bound", "col_pairs", "col_support",
    "col_world", "col_dist", "col_wa", "col_wb", "col_normal", "col_rows", "col_which",
    "col_result", "col_scalars",
)  # fmt: skip
FIELDS = (
    KINEMATIC_TABLES
    + KINEMATIC_BUFFERS
    + tuple(f"check_{b}" for b in KINEMATIC_BUFFERS)
    + STATE
    + PLAN
    + PARAMETERS
    + COLLISION
)


@dataclass
class Workspace:
    """The packs ``F`` (float64), ``I`` (int64) and the layout ``L`` (one row per field:
    [pack 0/1, offset, d0, d1, d2]); ``views[name]`` is each field's view."""

    F: np.ndarray
    I: np.ndarray  # noqa: E741
    L: np.ndarray
    views: dict[str, np.ndarray]

    @classmethod
    def pack(cls, arrays: dict[str, np.ndarray]) -> Workspace:
        """Pack ``arrays`` (every name of :data:`FIELDS`); returns the workspace with views."""
        missing = set(FIELDS) - set(arrays)
        if missing:
            raise KeyError(f"workspace fields missing: {sorted(missing)}")
        is_int = {name: arrays[name].dtype.kind in "biu" for name in FIELDS}
        sizes = [0, 0]
        L = np.zeros((len(FIELDS), 5), dtype=np.int64)
        for k, name in enumerate(FIELDS):
            a = arrays[name]
            if a.ndim > 3:
                raise ValueError(f"{name}: at most 3 dimensions")
            pack = 1 if is_int[name] else 0
            shape = (*a.shape, 1, 1, 1)[:3]
            L[k] = (pack, sizes[pack], shape[0], shape[1], shape[2])
            sizes[pack] += a.size
        F = np.zeros(max(sizes[0], 1))
        I = np.zeros(max(sizes[1], 1), dtype=np.int64)  # noqa: E741
        views: dict[str, np.ndarray] = {}
        for k, name in enumerate(FIELDS):
            a = arrays[name]
            pack, off = int(L[k, 0]), int(L[k, 1])
            target = I if pack else F
            view = target[off : off + a.size].reshape(a.shape)
            view[...] = a
            views[name] = view
        return cls(F=F, I=I, L=L, views=views)
