"""What one cycle of the core writes (:class:`CycleOutput`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CycleOutput"]


@dataclass(frozen=True)
class CycleOutput:
    """What one :meth:`RedundancySolutionCore.execute` cycle writes, in port units.

    ``q_ref_out`` is None only when the inputs were rejected before any valid cycle.

    Self-collision, at the configuration the cycle was solved from: ``min_distance_mm`` the
    smallest distance of the robot's collision pairs [mm] (inf without pairs),
    ``closest_pair`` the links of that pair, ``collision_limited`` True when the collision
    constraint bound the step (a task — a held hand included — gave way to it;
    ``docs/algorithms.md`` §14)."""

    q_ref_out: np.ndarray | None
    xyzR_out: np.ndarray | None
    redun_cur_out: np.ndarray | None
    status_out: np.ndarray
    error: str | None = None
    min_distance_mm: float = math.inf
    closest_pair: tuple[str, str] | None = None
    collision_limited: bool = False
    escaping: bool = False  # the cycle moved toward an IK configuration out of a stall (§7.7)

    @classmethod
    def of_cycle(
        cls,
        q_ref_out: np.ndarray,
        xyzR_out: np.ndarray,
        redun_cur_out: np.ndarray,
        status_out: np.ndarray,
        min_distance_mm: float,
        closest_pair: tuple[str, str] | None,
        collision_limited: bool,
    ) -> CycleOutput:
        """A valid cycle's output (no error, not escaping), built without the frozen
        dataclass's per-field ``object.__setattr__`` (the compiled cycle's fast path): its
        attributes in one dictionary literal."""
        out = _new(cls)
        _set(
            out,
            "__dict__",
            {
                "q_ref_out": q_ref_out,
                "xyzR_out": xyzR_out,
                "redun_cur_out": redun_cur_out,
                "status_out": status_out,
                "error": None,
                "min_distance_mm": min_distance_mm,
                "closest_pair": closest_pair,
                "collision_limited": collision_limited,
                "escaping": False,
            },
        )
        return out


_new = object.__new__
_set = object.__setattr__
