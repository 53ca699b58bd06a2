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
