"""Joint-limit avoidance in the null space of the tasks: the *preferred step* of every cycle.

Near a position limit a coordinate gets a preferred step away from it,

    p_i = g · s̄_i · smooth(1 − d_i / (μ · range_i)),   d_i = distance to the nearer limit,

directed inward (s̄_i = the coordinate's velocity limit × period, g = ``gain``, μ = ``margin``,
smooth(t) = t²(3 − 2t) on [0, 1], 0 outside the zone). Far from the limits (d_i ≥ μ · range_i)
p_i = 0 exactly, so the step is the plain minimum-norm one there; p is continuous in the
configuration, so nothing chatters at the zone's edge. Coordinates without a finite range and
coordinates the cycle may not move get 0.

The solver (:mod:`.step`, :mod:`.compiled`) takes p as its starting point: it solves the
prioritised tasks for what p leaves of their errors, e₁ − J₁p and e₂ − J₂p, and adds p, i.e.
Δx = p + J^#(e − J p) = J^# e + (I − J^# J) p per level — p acts only in the null space of the
tasks (exactly, where nothing is damped), so a held hand and a moving hand are not disturbed.

It keeps joints off their limits while the tasks leave room; it does not get a hand out of a
stall where the task itself drives joints into their limits (docs/algorithms.md §7.6).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)

__all__ = ["preferred_step", "preferred_step_reference"]


def preferred_step_reference(
    x: np.ndarray,
    free: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    max_step: np.ndarray,
    margin: float,
    gain: float,
) -> np.ndarray:
    """p (n,) for the coordinates ``x`` (SI) with ranges [``lower``, ``upper``] (NumPy; the
    compiled :func:`preferred_step` computes the same)."""
    p = np.zeros_like(x)
    if margin <= 0.0 or gain <= 0.0:
        return p
    for i in range(x.shape[0]):
        lo, hi = float(lower[i]), float(upper[i])
        if not (free[i] and math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            continue
        zone = margin * (hi - lo)
        below, above = float(x[i]) - lo, hi - float(x[i])
        d = min(below, above)
        if d >= zone:
            continue
        t = min(1.0, 1.0 - d / zone)
        p[i] = (
            gain * float(max_step[i]) * t * t * (3.0 - 2.0 * t) * (1.0 if below < above else -1.0)
        )
    return p


@njit(cache=True)
def preferred_step(
    x: np.ndarray,
    free: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    max_step: np.ndarray,
    margin: float,
    gain: float,
    p: np.ndarray,
) -> None:
    """:func:`preferred_step_reference`, compiled; writes p into ``p``."""
    p[:] = 0.0
    if margin <= 0.0 or gain <= 0.0:
        return
    for i in range(x.shape[0]):
        lo, hi = lower[i], upper[i]
        if not (free[i] and math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            continue
        zone = margin * (hi - lo)
        below, above = x[i] - lo, hi - x[i]
        d = min(below, above)
        if d >= zone:
            continue
        t = min(1.0, 1.0 - d / zone)
        p[i] = gain * max_step[i] * t * t * (3.0 - 2.0 * t) * (1.0 if below < above else -1.0)
