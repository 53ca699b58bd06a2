"""The task rows of one cycle of the reference implementation: J Δx = e, one block per
controlled quantity, over the n active coordinates (SI: m, rad).

Each builder states its error ``e`` (target − current, in the frame O of the original
configuration), its Jacobian ``J`` (the rate of the quantity per active coordinate) and the
tolerance against which convergence is judged. The compiled cycle (:mod:`.compiled`) builds the
same rows in the same order (``tests/core/test_compiled.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["Task", "coordinate_task", "fade", "pose_task", "swivel_task"]


@dataclass(frozen=True)
class Task:
    """Rows ``J Δx = e`` and the errors that decide convergence.

    Attributes:
        J: (m, n) Jacobian over the active coordinates.
        e: (m,) the error this cycle's step should remove (clamped where stated).
        errors: (error, tolerance) pairs of the unclamped error's norms (m or rad).
    """

    J: np.ndarray
    e: np.ndarray
    errors: tuple[tuple[float, float], ...]


def pose_task(
    current: np.ndarray,
    target: np.ndarray,
    jacobian: np.ndarray,
    tolerances: tuple[float, float],
    max_step: tuple[float, float] | None,
) -> Task:
    """A control point's pose.

    Error: e = [p* − p; log₃(R* Rᵀ)] — position [m] and rotation vector [rad] of the remaining
    rotation, both in O, from ``current`` and ``target`` (4 × 4, O). Jacobian: ``jacobian``
    (6 × n), the control point's linear and angular velocity in O per active coordinate.
    Convergence: ‖e_p‖ ≤ ``tolerances[0]`` [m] and ‖e_R‖ ≤ ``tolerances[1]`` [rad]. With
    ``max_step`` (linear [m], angular [rad] per cycle) each part of e is scaled down to at most
    that norm (a moving hand approaches at the speed limits; a held one is not clamped)."""
    e = np.empty(6)
    e[:3] = target[:3, 3] - current[:3, 3]
    e[3:] = pin.log3(target[:3, :3] @ current[:3, :3].T)
    errors = (
        (float(np.linalg.norm(e[:3])), tolerances[0]),
        (float(np.linalg.norm(e[3:])), tolerances[1]),
    )
    if max_step is not None:
        for part, limit in ((slice(0, 3), max_step[0]), (slice(3, 6), max_step[1])):
            norm = float(np.linalg.norm(e[part]))
            if norm > limit:
                e[part] *= limit / norm
    return Task(jacobian, e, errors)


def fade(value: float, off: float, on: float) -> float:
    """0 below ``off``, 1 above ``on``, smoothstep t²(3 − 2t) between (continuous, C¹)."""
    t = min(1.0, max(0.0, (value - off) / (on - off)))
    return t * t * (3.0 - 2.0 * t)


def swivel_task(
    swivel: float,
    target: float,
    jacobian: np.ndarray,
    measures: tuple[float, float],
    fades: tuple[float, float, float, float],
    tolerance: float,
    max_step: float,
) -> Task:
    """An arm's swivel (elbow) angle ψ.

    Error: e = w · wrap(ψ* − ψ) [rad], wrapped to (−π, π] and clamped to ±``max_step`` [rad per
    cycle]. Jacobian: w · ∂ψ/∂x (1 × n). The weight w = fade(a) · fade(b) of the two measures
    of how well ψ is defined (``measures``; ``fades`` = (a_off, a_on, b_off, b_on)) fades the
    row out where the elbow angle is undefined (straight arm, wrist over the shoulder): w = 0
    gives an empty task. Convergence: |ψ* − ψ| ≤ ``tolerance`` [rad]."""
    a_off, a_on, b_off, b_on = fades
    w = fade(measures[0], a_off, a_on) * fade(measures[1], b_off, b_on)
    err = math.remainder(target - swivel, 2 * math.pi)
    errors = ((abs(err), tolerance),)
    clamped = max(-max_step, min(max_step, err))
    if w <= 0:
        return Task(np.zeros((0, jacobian.shape[0])), np.zeros(0), errors)
    return Task(w * jacobian[None, :], np.array([w * clamped]), errors)


def coordinate_task(n: int, column: int, target: float, value: float, tolerance: float) -> Task:
    """One active coordinate driven to a redundant-axis target (vehicle x, y, θ, waist).

    Error: e = x* − x [m or rad]. Jacobian: the unit row of ``column`` (1 × ``n``).
    Convergence: |e| ≤ ``tolerance``."""
    row = np.zeros((1, n))
    row[0, column] = 1.0
    err = target - value
    return Task(row, np.array([err]), ((abs(err), tolerance),))
