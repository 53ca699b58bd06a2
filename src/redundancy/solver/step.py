"""One solver step of the redundancy resolution: prioritised damped least squares with joint
limits, redundant-axis limits and velocity limits.

Given the current active coordinates ``x`` (n, SI) and task rows ``J Δx = e``:

* level 1 (*strict*): held control points and limit constraints — solved first;
* level 2: the moving control points, swivel-angle tasks and redundant-axis tasks — solved in the
  null space of level 1 (task priority: a strict task is never traded against a level-2 one).

With column weights W (diagonal, default identity) and the damped pseudo-inverse ``#`` of
:mod:`.damping`, in weighted coordinates y = W^{1/2} Δx (J̃ = J W^{-1/2}):

    y₁ = J̃₁^# e₁,   N₁ = I − J̃₁^# J̃₁,
    y  = y₁ + N₁ (J̃₂ N₁)^# (e₂ − J̃₂ y₁),   Δx = W^{-1/2} y,

which is the weighted minimum-norm step when nothing is singular (Siciliano–Slotine priority).

Limits, enforced in a loop of at most ``max_iterations`` solves:

* position limits of every coordinate (robot model ∩ redundant-axis limits): a coordinate whose
  step would leave its range is locked at the range's end and the step re-solved without it;
* redundant-axis limits of the swivel angles: when the linearised ψ + Jψ Δx would leave its
  range, the row Jψ Δx = (limit − ψ) joins level 1 and the step is re-solved;
* velocity limits: the whole step is scaled by one factor so that no coordinate exceeds
  ``max_step`` (= velocity limit × period) and the vehicle's (x, y) step stays within its
  translational limit; scaling keeps the step's direction, so strict tasks stay satisfied to first
  order;
* finally the step is clipped to the box [max(−s, min(lo − x, s)), min(s, max(hi − x, −s))]:
  a coordinate outside its range moves back at most at its velocity limit and never further out.

Self-collision (``collision_J``, ``collision_b``): inequality rows J_d Δx ≥ b (one per pair
closer than the influence distance, b the velocity damper of :mod:`redundancy.core`). They
outrank every task: a row the step would violate joins the level-0 set and is pinned, and the
step is re-solved. Level 0 is solved as inequalities first (:func:`level0_multipliers`): the
rows that bind at level 0 alone (λ > 0) are equalities, y₀ = J̃₀ᵀλ, N₀ = I − J̃ₐ^# J̃ₐ; the other
pinned rows follow as equalities at their rates in N₀ (level 0b); level 1 in the null space of
level 0, level 2 in that of both (docs/algorithms.md §14). After the velocity scaling the step
is scaled down further if a row is still violated (the iteration budget ran out):
s·J_d Δx ≥ min(b, 0).

Coordinates that are not ``free`` (locked axes, the other arm when it is not controlled) get a step
of exactly 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .damping import Damping, damped_inverse

__all__ = ["StepProblem", "StepResult", "SwivelLimit", "solve_step"]


@dataclass
class SwivelLimit:
    """Range [lower, upper] (rad) of a swivel angle ψ with gradient ``jacobian`` (n,)."""

    jacobian: np.ndarray
    value: float
    lower: float
    upper: float


@dataclass
class StepProblem:
    """Everything one step needs; arrays are SI and over the n active coordinates."""

    x: np.ndarray
    free: np.ndarray  # bool
    lower: np.ndarray
    upper: np.ndarray
    max_step: np.ndarray  # per-coordinate |Δx| bound (velocity limit × period)
    strict_J: np.ndarray  # (m1, n)
    strict_e: np.ndarray  # (m1,)
    task_J: np.ndarray  # (m2, n)
    task_e: np.ndarray  # (m2,)
    weights: np.ndarray  # (n,) > 0
    planar: tuple[int, int, float] | None = None  # (ix, iy, max planar step [m])
    swivel_limits: list[SwivelLimit] = field(default_factory=list)
    # the preferred step p (n,) of .limit_avoidance: solved from, so it acts in the null space
    preferred: np.ndarray | None = None
    collision_J: np.ndarray | None = None  # (mc, n): inequality rows J Δx ≥ b, above level 1
    collision_b: np.ndarray | None = None  # (mc,)


@dataclass
class StepResult:
    dx: np.ndarray
    condition: float  # σ_min/σ_max of the matrices inverted in the last solve (the smaller)
    iterations: int
    locked: np.ndarray  # coordinates locked at a position limit
    scale: float  # velocity scaling applied (1 = none)
    collision_active: int = 0  # collision rows at level 0 (the constraint bound the step)


LIMIT_TOL = 1e-12
NULL_SPACE_EPS = 1e-9  # σ_max(J₂N₁) below this × ‖J₂‖ counts as an empty null space
DUAL_TOL = 1e-15  # level 0's multipliers: a gradient or λ at most this counts as 0
REPAIR_RHO = 1e-8  # the repair's metric: HOLD's null space softened by λ² + this (SI)
REPAIR_REG = 1e-9  # ... its dual's regularisation, relative to its largest diagonal entry


def _solve(
    J1: np.ndarray,
    e1: np.ndarray,
    J2: np.ndarray,
    e2: np.ndarray,
    damping: Damping,
) -> tuple[np.ndarray, float]:
    k = J1.shape[1] if J1.size else J2.shape[1]
    condition = 1.0
    if J1.shape[0]:
        inv1 = damped_inverse(J1, damping)
        y = inv1.pinv @ e1
        N = np.eye(k) - inv1.pinv @ J1
        condition = inv1.condition
    else:
        y = np.zeros(k)
        N = np.eye(k)
    if J2.shape[0]:
        y, c2 = _task_level(y, N, J2, e2, damping)
        condition = min(condition, c2)
    return y, condition


def _task_level(
    y: np.ndarray, N: np.ndarray, J2: np.ndarray, e2: np.ndarray, damping: Damping
) -> tuple[np.ndarray, float]:
    """The last level (the tasks) in the null space N of the levels above: y + N (J₂N)^#
    (e₂ − J₂y) and its condition, 0 when nothing of J₂ is left in N (a singular task)."""
    inv2 = damped_inverse(J2 @ N, damping)
    y = y + N @ (inv2.pinv @ (e2 - J2 @ y))
    projected = float(inv2.sigma[0]) if inv2.sigma.size else 0.0
    vanished = projected <= NULL_SPACE_EPS * float(np.linalg.norm(J2))
    return y, 0.0 if vanished else inv2.condition


def level0_multipliers(J0: np.ndarray, e0: np.ndarray, mu: float) -> np.ndarray:
    """The multipliers λ ≥ 0 of level 0's inequalities alone, min ½‖y‖² s.t. J₀ y ≥ e₀
    (y = J₀ᵀλ), with the damping μ = λ² of §6 as its regularisation: λ minimises
    ½λᵀ(J₀J₀ᵀ + μI)λ − e₀ᵀλ over λ ≥ 0. When every row binds, λ = (J₀J₀ᵀ + μI)⁻¹e₀ and
    y = J₀^# e₀ (the damped least-squares solution of the rows as equalities). A row with λ = 0
    is satisfied by the push of the others (a near-duplicate row at a lower rate)."""
    return dual_multipliers(J0 @ J0.T + mu * np.eye(J0.shape[0]), e0)


def dual_multipliers(H: np.ndarray, e0: np.ndarray) -> np.ndarray:
    """λ ≥ 0 minimising ½λᵀHλ − e₀ᵀλ (H symmetric positive definite, m × m, m small). Exact
    active set (Lawson–Hanson): start from λ = 0, free the row of largest gradient, solve on
    the free rows, step back to the boundary when a free λ turns ≤ 0."""
    m = H.shape[0]
    if m == 0 or not float(np.max(e0)) > DUAL_TOL:
        return np.zeros(m)  # λ = 0 is optimal: what the active set below returns
    lam = np.linalg.solve(H, e0)
    if np.all(lam > 0.0):
        return lam
    lam = np.zeros(m)
    free = np.zeros(m, dtype=bool)
    for _ in range(3 * m + 1):
        w = e0 - H @ lam
        w[free] = -np.inf
        j = int(np.argmax(w))
        if w[j] <= DUAL_TOL:
            break
        free[j] = True
        for _ in range(3 * m + 1):
            z = np.zeros(m)
            idx = np.flatnonzero(free)
            z[idx] = np.linalg.solve(H[np.ix_(idx, idx)], e0[idx])
            if np.all(z[idx] > 0.0):
                lam = z
                break
            alpha, block = 1.0, -1
            for i in idx:
                if z[i] <= 0.0:
                    ratio = lam[i] / (lam[i] - z[i]) if lam[i] > z[i] else 0.0
                    if ratio < alpha or block < 0:
                        alpha, block = ratio, int(i)
            lam = lam + alpha * (z - lam)
            for i in idx:
                if i == block or lam[i] <= DUAL_TOL:
                    free[i] = False
                    lam[i] = 0.0
    return lam


def _level(
    y: np.ndarray, N: np.ndarray, J: np.ndarray, e: np.ndarray, damping: Damping
) -> tuple[np.ndarray, np.ndarray, float]:
    """One more priority level in the null space N: y + N (J N)^# (e − J y), its null space
    N (I − (J N)^# J N) and the condition of J N."""
    A = J @ N
    inv = damped_inverse(A, damping)
    y = y + N @ (inv.pinv @ (e - J @ y))
    N = N @ (np.eye(N.shape[0]) - inv.pinv @ A)
    return y, N, inv.condition


def _solve_three(
    J0: np.ndarray,
    e0: np.ndarray,
    pinned: np.ndarray,
    J1: np.ndarray,
    e1: np.ndarray,
    J2: np.ndarray,
    e2: np.ndarray,
    damping: Damping,
) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
    """Level 0 (the collision rows of the set, non-empty) above levels 1 and 2.

    Level 0 splits by :func:`level0_multipliers`: the rows with λ > 0 (they bind at level 0
    alone: a pair pushed out from inside the margin) are equalities, y₀ = J₀ᵀλ,
    N₀ = I − J̃ₐ^# J̃ₐ; the ``pinned`` rows among the others (chosen by :func:`solve_step` when
    a lower level's step violated them) follow as equalities at their rates in N₀ (level 0b);
    the rest of the set is satisfied by y₀ and stays an inequality, checked after the solve.
    Then level 1 in the null space of level 0, level 2 in that of levels 0 and 1.
    Returns y, the condition, the null space of level 0 and the rows held as equalities."""
    k = J0.shape[1]
    full = damped_inverse(J0, damping)
    lam = level0_multipliers(J0, e0, full.lambda_sq)
    binding = lam > 0.0
    y = J0.T @ lam
    alone = np.minimum(e0, J0 @ y)  # what level 0 alone reached (μ: a binding row a bit short)
    condition = 1.0
    N = np.eye(k)
    if binding.all():
        N = N - full.pinv @ J0
        condition = full.condition
    elif binding.any():
        inv0 = damped_inverse(J0[binding], damping)
        N = N - inv0.pinv @ J0[binding]
        condition = inv0.condition
    second = pinned & ~binding
    if second.any():
        y, N, _ = _level(y, N, J0[second], e0[second], damping)
    N0 = N
    # what the lower levels must leave: level 0b's compromise, and inside the margin (e > 0:
    # pushed apart) at least level 0 alone
    reached = np.minimum(e0, J0 @ y)
    reached = np.where(e0 > 0.0, np.maximum(reached, alone), reached)
    if J1.shape[0]:
        y, N, c1 = _level(y, N, J1, e1, damping)
        condition = min(condition, c1)
    if J2.shape[0]:
        y, c2 = _task_level(y, N, J2, e2, damping)
        condition = min(condition, c2)
    y = repaired(y, J0, reached, J1, damping)
    return y, condition, N0, binding | pinned


def repaired(
    y: np.ndarray, J0: np.ndarray, reached: np.ndarray, J1: np.ndarray, damping: Damping
) -> np.ndarray:
    """The step y with no row of level 0 below what level 0 alone reached, J₀ y ≥ ``reached``.

    Levels 0b, 1 and 2 are damped solves: where level 0b's rows are nearly parallel (pairs of
    neighbouring links on one spot) its inverse is damped and its null space is not one, so
    level 0b's compromise and the lower levels' step leaking through it can carry a row below
    its rate — a pair inside the margin then approaches, and the final scaling stops the
    whole step. When that
    happens, the smallest correction that restores every row, kept out of level 1 (HOLD, kept
    control points) where a way exists: min ½ δᵀ(J₁ᵀJ₁ + ρI)δ s.t. J₀ (y + δ) ≥ reached,
    ρ = λ²(J₁) + ``REPAIR_RHO``, i.e. δ = P J₀ᵀ ν with P = I − J₁ᵀ(J₁J₁ᵀ + ρI)⁻¹J₁ (P = I
    without level 1) and ν ≥ 0 from :func:`dual_multipliers` on H = J₀ P J₀ᵀ (+ a relative
    ``REPAIR_REG``). A row left as it is costs nothing: y is returned unchanged unless a row
    is short by more than ``LIMIT_TOL``."""
    g = reached - J0 @ y
    if not float(np.max(g)) > LIMIT_TOL:
        return y
    k = J0.shape[1]
    P = np.eye(k)
    if J1.shape[0]:
        rho = damped_inverse(J1, damping).lambda_sq + REPAIR_RHO
        P = P - J1.T @ np.linalg.solve(J1 @ J1.T + rho * np.eye(J1.shape[0]), J1)
    D = P @ J0.T
    H = J0 @ D
    H = H + REPAIR_REG * max(float(np.max(np.diag(H))), 1e-300) * np.eye(H.shape[0])
    out: np.ndarray = y + D @ dual_multipliers(H, g)
    return out


def collision_scale(J: np.ndarray, b: np.ndarray, dx: np.ndarray, s: float) -> float:
    """The largest factor ≤ ``s`` with factor · J Δx ≥ min(b, 0) for every row (0 if none)."""
    for i in range(J.shape[0]):
        rate = float(J[i] @ dx) * s
        bound = min(float(b[i]), 0.0)
        if rate < bound - LIMIT_TOL:
            s = max(0.0, s * bound / rate) if rate < 0 else 0.0
    return s


def solve_step(problem: StepProblem, damping: Damping, max_iterations: int = 8) -> StepResult:
    """Solve one step; see the module docstring."""
    p = problem
    n = p.x.shape[0]
    free = p.free.copy()
    locked = np.zeros(n, dtype=bool)
    fixed = np.zeros(n)  # steps of locked coordinates
    lo_step = p.lower - p.x
    hi_step = p.upper - p.x
    box_lo = np.maximum(-p.max_step, np.minimum(lo_step, p.max_step))
    box_hi = np.minimum(p.max_step, np.maximum(hi_step, -p.max_step))
    extra_J: list[np.ndarray] = []
    extra_e: list[float] = []
    constrained: set[int] = set()
    cJ = p.collision_J if p.collision_J is not None else np.zeros((0, n))
    cb = p.collision_b if p.collision_b is not None else np.zeros(0)
    level0: list[int] = []  # collision rows in the set of level 0, in the order they joined
    pinned = np.zeros(cb.shape[0], dtype=bool)  # ... held as equalities below the binding ones
    dx = np.zeros(n)
    preferred = np.zeros(n) if p.preferred is None else np.where(p.free, p.preferred, 0.0)
    condition = 1.0
    iterations = 0
    for iterations in range(1, max_iterations + 1):  # noqa: B007
        cols = np.flatnonzero(free)
        scale = 1.0 / np.sqrt(p.weights[cols])
        J1 = p.strict_J if not extra_J else np.vstack([p.strict_J, np.array(extra_J)])
        e1 = p.strict_e if not extra_e else np.concatenate([p.strict_e, extra_e])
        start = fixed.copy()  # locked steps, and the preferred step of the free coordinates
        start[cols] += preferred[cols]
        e1 = e1 - J1 @ start
        e2 = p.task_e - p.task_J @ start
        held = np.zeros(0, dtype=bool)
        if cols.size and level0:
            J0 = cJ[level0]
            e0 = cb[level0] - J0 @ start
            y, condition, _, held = _solve_three(
                J0[:, cols] * scale,
                e0,
                pinned[level0],
                J1[:, cols] * scale,
                e1,
                p.task_J[:, cols] * scale,
                e2,
                damping,
            )
        elif cols.size:
            y, condition = _solve(J1[:, cols] * scale, e1, p.task_J[:, cols] * scale, e2, damping)
        else:
            y, condition = np.zeros(0), 0.0
        dx = start
        dx[cols] += y * scale
        # collision rows (inequalities) the step violates join the set, pinned: held as
        # equalities at their rates below the binding ones (level 0b) from now on
        as_equality = np.zeros(cb.shape[0], dtype=bool)
        if held.size:
            as_equality[level0] = held
        violated = [
            i
            for i in range(cb.shape[0])
            if not as_equality[i] and not pinned[i] and float(cJ[i] @ dx) < float(cb[i]) - LIMIT_TOL
        ]
        if violated:
            for i in violated:
                if i not in level0:
                    level0.append(i)
                pinned[i] = True
            continue
        # swivel-angle limits (linearised): constrain the ones the step would cross
        crossed = False
        for i, lim in enumerate(p.swivel_limits):
            if i in constrained:
                continue
            predicted = lim.value + float(lim.jacobian @ dx)
            if predicted > lim.upper or predicted < lim.lower:
                # the row Jψ Δx = bound − ψ: onto the bound, or back toward it from outside
                bound = lim.upper if predicted > lim.upper else lim.lower
                extra_J.append(lim.jacobian)
                extra_e.append(bound - lim.value)
                constrained.add(i)
                crossed = True
        if crossed:
            continue
        # position limits: lock the coordinates the step would carry out of range
        out = free & ((dx < lo_step - LIMIT_TOL) | (dx > hi_step + LIMIT_TOL))
        if not out.any():
            break
        fixed[out] = np.clip(dx[out], box_lo[out], box_hi[out])
        free &= ~out
        locked |= out
    # velocity limits: one scale factor for the whole step
    s = 1.0
    big = np.abs(dx) > p.max_step
    if big.any():
        s = float(np.min(p.max_step[big] / np.abs(dx[big])))
    if p.planar is not None:
        ix, iy, limit = p.planar
        norm = float(np.hypot(dx[ix], dx[iy]))
        if norm * s > limit:
            s = limit / norm
    s = collision_scale(cJ, cb, dx, s)
    dx *= s
    np.clip(dx, box_lo, box_hi, out=dx)
    dx[~p.free] = 0.0
    return StepResult(
        dx=dx,
        condition=condition,
        iterations=iterations,
        locked=locked,
        scale=s,
        collision_active=len(level0),
    )
