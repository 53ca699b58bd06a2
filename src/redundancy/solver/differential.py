"""The differential base's no-sideways rule, a hard constraint of every step.

A differential base cannot move sideways: its step (Δx, Δy, Δθ) in the frame O has no lateral
component at the mid-step heading φ = θ + Δθ/2,

    −sin φ · Δx + cos φ · Δy = 0   ⇔   (Δx, Δy) = v · (cos φ, sin φ)

for a signed forward distance v. The step is solved with v in place of (Δx, Δy): every
Jacobian's x column becomes ``J_x cos θ + J_y sin θ`` (the linearisation at the current heading)
and y is not free, so the tasks — hands, elbows, the base's own x and y targets — drive the base
by turning and driving (:func:`drive_columns`). The solved v is then laid along the exact
mid-step heading (:func:`drive_step`), so the rule holds to rounding, whatever Δθ is; the same
projection is applied again after any later shortening of the step, and the step is scaled (Δx,
Δy together, so the rule still holds) to keep x and y inside their bounds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)

__all__ = ["drive_columns", "drive_step"]


@njit(cache=True)
def drive_columns(J: np.ndarray, rows: int, cx: int, cy: int, theta: float) -> None:
    """In place, for the first ``rows`` rows of ``J``: column ``cx`` := J_x cos θ + J_y sin θ (the
    rate of the forward distance v), column ``cy`` := 0."""
    c, s = math.cos(theta), math.sin(theta)
    for i in range(rows):
        J[i, cx] = J[i, cx] * c + J[i, cy] * s
        J[i, cy] = 0.0


@njit(cache=True)
def drive_step(
    x: np.ndarray,
    dx: np.ndarray,
    cx: int,
    cy: int,
    ct: int,
    lower: np.ndarray,
    upper: np.ndarray,
    from_speed: bool,
) -> None:
    """In place: (Δx, Δy) := v (cos φ, sin φ) at the mid-step heading φ = θ + Δθ/2, with
    v = Δx (``from_speed``: the solved forward distance) or the projection of (Δx, Δy) on that
    heading; then (Δx, Δy) scaled so that x and y stay in [lower, upper] (or go no further out)."""
    phi = x[ct] + 0.5 * dx[ct]
    c, s = math.cos(phi), math.sin(phi)
    v = dx[cx] if from_speed else dx[cx] * c + dx[cy] * s
    ddx, ddy = v * c, v * s
    scale = 1.0
    for col, d in ((cx, ddx), (cy, ddy)):
        if d > 0.0 and x[col] + d > upper[col]:
            scale = min(scale, max(0.0, (upper[col] - x[col]) / d))
        elif d < 0.0 and x[col] + d < lower[col]:
            scale = min(scale, max(0.0, (lower[col] - x[col]) / d))
    dx[cx] = ddx * scale
    dx[cy] = ddy * scale
