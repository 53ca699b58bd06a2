"""One float64 and one int64 array holding every array of the compiled cycle.

A numba call checks the type of every array argument, a cost per argument (docs/benchmarks.md);
the compiled cycle uses about ninety arrays. The :class:`Workspace` packs them into two arrays
plus a layout table, and the objects that own them (the core, its kinematics) keep *views* into
the packs, so a service call that changes an array is seen by the next cycle, and the cycle's
results are seen by Python.
Boolean arrays are stored as int64 (0/1).

Every field is declared once, with the attribute that owns it: the kinematics' tables and
buffers in :mod:`redundancy.kinematics.kinematics` (``COMPILED_TABLES``, ``COMPILED_BUFFERS``),
the collision ones in :class:`~redundancy.kinematics.collision.CollisionKinematics` (``TABLES``,
``BUFFERS``), the core's state and plan here (:data:`STATE_FIELDS`, :data:`PLAN_FIELDS`). The
order of :data:`FIELDS` is the kernel's: :mod:`redundancy.core.compiled` reads field ``k`` as
row ``k`` of the layout table (``tests/core/test_workspace.py`` checks its unpacking against
this declaration).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics.collision import CollisionKinematics
from ..kinematics.kinematics import COMPILED_BUFFERS, COMPILED_TABLES

__all__ = [
    "COLLISION",
    "ESCAPE",
    "ESCAPE_FIELDS",
    "FIELDS",
    "KINEMATIC_BUFFERS",
    "KINEMATIC_TABLES",
    "LEAD",
    "LEAD_FIELDS",
    "PARAMETERS",
    "PLAN",
    "PLAN_FIELDS",
    "SCRATCH",
    "STATE",
    "STATE_FIELDS",
    "Workspace",
]

KINEMATIC_TABLES = tuple(name for name, _ in COMPILED_TABLES)
"""The compiled kinematics' tables (declared with their attributes in
:data:`redundancy.kinematics.kinematics.COMPILED_TABLES`)."""
KINEMATIC_BUFFERS = tuple(name for name, _ in COMPILED_BUFFERS)
"""The compiled kinematics' buffers (:data:`~redundancy.kinematics.kinematics.COMPILED_BUFFERS`);
the workspace holds them twice: the cycle's kinematics and, prefixed ``check_``, the kinematics
that verifies the commanded configuration."""

STATE_FIELDS: tuple[tuple[str, str], ...] = (
    ("frame", "_frame_array"), ("held_pose", "_held_pose"), ("held_swivel", "_held_swivel"),
    ("latch", "_latch"), ("redun_ref", "_redun_ref"), ("redun_init", "_redun_init"),
    ("prev_q", "_prev_q"), ("has_prev", "_has_prev"), ("escape_arm", "_escape_arm"),
    ("escape_goal", "_escape_goal"), ("escape_gain", "_escape_gain"),
)  # fmt: skip
"""The core's state between cycles: (field, attribute of the core holding it)."""
PLAN_FIELDS: tuple[tuple[str, str], ...] = (
    ("free", "free"), ("lower", "lower"), ("upper", "upper"), ("arm_role", "arm_role"),
    ("elbow_task", "elbow_task"), ("elbow_redun", "elbow_redun"), ("coord_cols", "coord_cols"),
    ("coord_redun", "coord_redun"), ("coord_tol", "coord_tol"), ("sw_on", "swivel_limit"),
    ("sw_lo", "swivel_lo"), ("sw_hi", "swivel_hi"),
)  # fmt: skip
"""The cycle plan: (field, attribute of :class:`~redundancy.core.plan.CyclePlan`)."""
STATE = tuple(name for name, _ in STATE_FIELDS)
PLAN = tuple(name for name, _ in PLAN_FIELDS)
PARAMETERS = (
    "to_si", "vehicle_slots", "vehicle_cols", "redundant_to_si", "model_lower", "model_upper",
    "weights", "max_step", "scalars", "iscalars", "slot_lower", "slot_upper", "slot_step",
    "input_lower", "input_upper",
)  # fmt: skip
"""Constants of the core computed from its robot and configuration (``core._setup_compiled``)."""
COLLISION = (
    *(f"col_{attribute}" for attribute in CollisionKinematics.TABLES),
    *(f"col_{attribute}" for attribute in CollisionKinematics.BUFFERS),
    "col_scalars",
)
"""The self-collision tables and buffers (``col_`` + the attribute of
:class:`~redundancy.kinematics.collision.CollisionKinematics`) and the core's collision
parameters."""
LEAD_FIELDS: tuple[tuple[str, str], ...] = (
    ("lead_history", "_history"), ("lead_state", "_history_state"),
    ("lead_slots", "_active_slots"), ("lead_slack", "_follow_slack"), ("lead_base", "_base"),
)  # fmt: skip
"""Reference continuity (:mod:`redundancy.core.lead`): the recent commands, their ring state, the
active slots, the envelope's widening and the base solved from (field, attribute of the core)."""
LEAD = (*(name for name, _ in LEAD_FIELDS), "lead_scalars")
"""The fields of :data:`LEAD_FIELDS` and the parameters [match tolerance, follow (0/1)]."""
ESCAPE_FIELDS: tuple[tuple[str, str], ...] = (
    ("escape_moving", "moving"), ("escape_par", "par"), ("escape_ring", "ring"),
    ("escape_target", "last_target"), ("escape_state", "state"),
)  # fmt: skip
"""The stall detector's arrays (field, attribute of :class:`~redundancy.core.escape.EscapeMonitor`;
a core without the monitor packs arrays of the same types that nothing reads)."""
ESCAPE = tuple(name for name, _ in ESCAPE_FIELDS)
SCRATCH = ("cycle_scratch",)
"""The compiled cycle's temporaries (``core.compiled.scratch_size`` floats): written and read
within one cycle, never kept."""
FIELDS = (
    KINEMATIC_TABLES
    + KINEMATIC_BUFFERS
    + tuple(f"check_{b}" for b in KINEMATIC_BUFFERS)
    + STATE
    + PLAN
    + PARAMETERS
    + COLLISION
    + LEAD
    + ESCAPE
    + SCRATCH
)
"""Every field, in the kernel's order (row ``k`` of the layout table is ``FIELDS[k]``)."""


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
        missing, unknown = set(FIELDS) - set(arrays), set(arrays) - set(FIELDS)
        if missing or unknown:
            raise KeyError(
                f"workspace fields missing: {sorted(missing)}, unknown: {sorted(unknown)}"
            )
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
