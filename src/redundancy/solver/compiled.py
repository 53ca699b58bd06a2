"""The solver step of :mod:`.step`, compiled with numba (the fast path of the control cycle).

Same algorithm, the same active sets and levels in the same order; :mod:`.step` is the readable
reference and the tests compare the two. The arithmetic of level 0 is arranged for its size
(damped inverses through their Cholesky factors, null spaces by the rank-m formula
N = I − KᵀK, products in loops: docs/algorithms.md §14), equal to rounding.

Inputs are preallocated arrays: the strict rows are the first ``m1`` rows of ``sJ``/``se``,
the level-2 rows the first ``m2`` of ``tJ``/``te``; swivel limits come as arrays over the arms
with a flag ``sw_on``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .damped_ls import (
    _add_product,
    _damped_gram,
    _frobenius,
    _residual,
    damped_pinv_in,
    damped_solve_in,
)
from .dense import block, flags, matmul_into, matvec_into, tail, vector
from .level_zero import _three_level_in, three_level_scratch_size
from .step import LIMIT_TOL, NULL_SPACE_EPS

LEVEL0_ROOM = 2
"""The scratch's room for level-0 rows, per coordinate: the level-0 temporaries grow with the
square of its rows, and the collision row buffer has one row per pair (hundreds); a step
rarely holds more rows at level 0 than it has coordinates (SmartPal5 hands-together: 15 of 18)."""

__all__ = [
    "_damped_gram",
    "solve_step_compiled",
    "solver_scratch_size",
]


@njit(cache=True)
def _two_level_in(
    J1: np.ndarray,
    e1: np.ndarray,
    J2: np.ndarray,
    e2: np.ndarray,
    thr: float,
    lmax: float,
    y: np.ndarray,
    work: np.ndarray,
) -> float:
    """Levels 1 and 2 without a level 0: y (k) into ``y``, N = I − J₁^# J₁ for level 2;
    returns the condition. Every temporary in ``work``."""
    k = J1.shape[1]
    m1, m2 = J1.shape[0], J2.shape[0]
    if m1 == 0:  # one level: no projection needed
        if m2 == 0:
            y[:] = 0.0
            return 1.0
        c2, _ = damped_solve_in(J2, e2, thr, lmax, y, work)
        return c2
    P1 = block(work, 0, k, m1)
    o = k * m1
    condition, _ = damped_pinv_in(J1, thr, lmax, P1, tail(work, o))
    matvec_into(P1, e1, y)
    if m2 > 0:
        N = matmul_into(P1, J1, block(work, o, k, k))
        o += k * k
        for i in range(k):
            for j in range(k):
                N[i, j] = (1.0 if i == j else 0.0) - N[i, j]
        A = matmul_into(J2, N, block(work, o, m2, k))
        o += m2 * k
        r2 = _residual(e2, J2, y, vector(work, o, m2))
        z = vector(work, o + m2, k)
        t = vector(work, o + m2 + k, k)
        c2, projected = damped_solve_in(A, r2, thr, lmax, z, tail(work, o + m2 + 2 * k))
        _add_product(y, N, z, t)
        if projected <= NULL_SPACE_EPS * _frobenius(J2):
            c2 = 0.0
        condition = min(condition, c2)
    return condition


@njit(cache=True)
def row_dot(A: np.ndarray, i: int, x: np.ndarray) -> float:
    """A[i] · x in a loop (a BLAS ``ddot`` call costs more than these ≤ 18 products)."""
    v = 0.0
    for c in range(x.shape[0]):
        v += A[i, c] * x[c]
    return v


@njit(cache=True)
def collision_scale(cJ: np.ndarray, cb: np.ndarray, mc: int, dx: np.ndarray, s: float) -> float:
    """The largest factor ≤ ``s`` with factor · J Δx ≥ min(b, 0) for every collision row."""
    for i in range(mc):
        rate = row_dot(cJ, i, dx) * s
        bound = min(cb[i], 0.0)
        if rate < bound - LIMIT_TOL:
            s = max(0.0, s * bound / rate) if rate < 0 else 0.0
    return s


@njit(cache=True)
def solver_scratch_size(n: int, m1: int, m2: int, mc: int, n_sw: int) -> int:
    """Floats of the scratch of :func:`solve_step_compiled` for ``n`` coordinates, ``m1``
    strict rows, ``m2`` level-2 rows, ``mc`` collision rows and ``n_sw`` swivel limits: room
    for up to :data:`LEVEL0_ROOM` · n rows at level 0 (a step with more takes its level-0
    scratch from the heap)."""
    r1 = m1 + n_sw
    own = 11 * n + n_sw + (2 * n + 2) * r1 + (n + 1) * m2 + (n + 8) * mc
    return own + three_level_scratch_size(max(r1, m2, min(mc, LEVEL0_ROOM * n)), n)


@njit(cache=True)
def solve_step_compiled(
    x: np.ndarray,
    free_in: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    max_step: np.ndarray,
    sJ: np.ndarray,
    se: np.ndarray,
    m1: int,
    tJ: np.ndarray,
    te: np.ndarray,
    m2: int,
    weights: np.ndarray,
    ix: int,
    iy: int,
    planar_limit: float,
    sw_jac: np.ndarray,
    sw_val: np.ndarray,
    sw_lo: np.ndarray,
    sw_hi: np.ndarray,
    sw_on: np.ndarray,
    threshold: float,
    max_damping: float,
    max_iterations: int,
    dx: np.ndarray,
    preferred: np.ndarray,
    cJ: np.ndarray,
    cb: np.ndarray,
    mc: int,
    scratch: np.ndarray,
) -> tuple[float, int, float, int]:
    """One step (see :func:`redundancy.solver.solve_step`); writes Δx into ``dx``.
    ``preferred`` is the preferred step p of :mod:`.limit_avoidance` (zeros: none). ``cJ``,
    ``cb``: the first ``mc`` rows are the collision inequalities J Δx ≥ b. ``scratch``: room
    for every temporary (1-D, C-contiguous, :func:`solver_scratch_size` floats; nothing in it
    outlives the call).
    Returns (condition, iterations, velocity scale, collision rows at level 0)."""
    n = x.shape[0]
    n_sw = sw_val.shape[0]
    r1 = m1 + n_sw
    W = scratch
    free = flags(W, 0, n)
    fixed = vector(W, n, n)
    lo_step = vector(W, 2 * n, n)
    hi_step = vector(W, 3 * n, n)
    box_lo = vector(W, 4 * n, n)
    box_hi = vector(W, 5 * n, n)
    cols = flags(W, 6 * n, n)
    scale = vector(W, 7 * n, n)
    start = vector(W, 8 * n, n)
    y = vector(W, 9 * n, n)
    o = 11 * n
    constrained = flags(W, o, n_sw)
    o += n_sw
    J1full = block(W, o, r1, n)
    o += r1 * n
    e1full = vector(W, o, r1)
    o += r1
    o_J1 = o
    o += r1 * n
    o_e1 = o
    o += r1
    o_J2 = o
    o += m2 * n
    o_e2 = o
    o += m2
    o_J0 = o
    o += mc * n
    in0 = flags(W, o, mc)
    order0 = flags(W, o + mc, mc)  # level-0 rows in the order they joined
    pinned = flags(W, o + 2 * mc, mc)  # ... held as equalities below the binding ones
    bound = flags(W, o + 3 * mc, mc)
    o_e0, o_pin0, o_held = o + 4 * mc, o + 5 * mc, o + 6 * mc
    violated = flags(W, o + 7 * mc, mc)
    rest = tail(W, o + 8 * mc)
    fixed[:] = 0.0
    for c in range(n):
        free[c] = 1 if free_in[c] else 0
        lo_step[c] = lower[c] - x[c]
        hi_step[c] = upper[c] - x[c]
        box_lo[c] = max(-max_step[c], min(lo_step[c], max_step[c]))
        box_hi[c] = min(max_step[c], max(hi_step[c], -max_step[c]))
    constrained[:] = 0
    extra = 0
    J1full[:, :] = 0.0
    e1full[:] = 0.0
    J1full[:m1] = sJ[:m1]
    e1full[:m1] = se[:m1]
    condition = 1.0
    iterations = 0
    dx[:] = 0.0
    in0[:] = 0
    order0[:] = 0
    pinned[:] = 0
    m0 = 0
    for it in range(1, max_iterations + 1):
        iterations = it
        k = 0
        for c in range(n):
            if free[c]:
                cols[k] = c
                k += 1
        rows1 = m1 + extra
        start[:] = fixed  # locked steps, and the preferred step of the free coordinates
        for c in range(k):
            scale[c] = 1.0 / np.sqrt(weights[cols[c]])
            if free_in[cols[c]]:
                start[cols[c]] += preferred[cols[c]]
        J1 = block(W, o_J1, rows1, k)
        e1 = _residual(e1full[:rows1], J1full[:rows1], start, vector(W, o_e1, rows1))
        J2 = block(W, o_J2, m2, k)
        e2 = _residual(te[:m2], tJ[:m2], start, vector(W, o_e2, m2))
        for r in range(rows1):
            for c in range(k):
                J1[r, c] = J1full[r, cols[c]] * scale[c]
        for r in range(m2):
            for c in range(k):
                J2[r, c] = tJ[r, cols[c]] * scale[c]
        bound[:] = 0
        yk = vector(y, 0, k)
        if k > 0 and m0 > 0:
            J0 = block(W, o_J0, m0, k)
            e0 = vector(W, o_e0, m0)
            pin0 = flags(W, o_pin0, m0)
            held = flags(W, o_held, m0)
            for r in range(m0):
                row = order0[r]
                e0[r] = cb[row] - row_dot(cJ, row, start)
                pin0[r] = pinned[row]
                for c in range(k):
                    J0[r, c] = cJ[row, cols[c]] * scale[c]
            work = rest
            need = three_level_scratch_size(max(rows1, m2, m0), k)
            if rest.shape[0] < need:  # more level-0 rows than the scratch has room for
                work = np.empty(need)
            condition = _three_level_in(
                J0, e0, pin0, J1, e1, J2, e2, threshold, max_damping, yk, held, work
            )
            for r in range(m0):
                bound[order0[r]] = held[r]
        elif k > 0:
            condition = _two_level_in(J1, e1, J2, e2, threshold, max_damping, yk, rest)
        else:
            condition = 0.0
        dx[:] = start
        for c in range(k):
            dx[cols[c]] += yk[c] * scale[c]
        # collision rows the step violates join the set; the ones that bind the smallest
        # correction of the step in level 0's null space are pinned (see .step)
        nv = 0
        for i in range(mc):
            if not bound[i] and not pinned[i] and row_dot(cJ, i, dx) < cb[i] - LIMIT_TOL:
                violated[nv] = i
                nv += 1
        if nv > 0:
            for r in range(nv):
                row = violated[r]
                if not in0[row]:
                    in0[row] = 1
                    order0[m0] = row
                    m0 += 1
                pinned[row] = 1
            continue
        crossed = False
        for i in range(n_sw):
            if not sw_on[i] or constrained[i]:
                continue
            predicted = sw_val[i] + row_dot(sw_jac, i, dx)
            if predicted > sw_hi[i] or predicted < sw_lo[i]:
                limit = sw_hi[i] if predicted > sw_hi[i] else sw_lo[i]
                J1full[m1 + extra] = sw_jac[i]
                e1full[m1 + extra] = limit - sw_val[i]
                extra += 1
                constrained[i] = 1
                crossed = True
        if crossed:
            continue
        any_out = False
        for c in range(n):
            if free[c] and (dx[c] < lo_step[c] - LIMIT_TOL or dx[c] > hi_step[c] + LIMIT_TOL):
                fixed[c] = min(max(dx[c], box_lo[c]), box_hi[c])
                free[c] = 0
                any_out = True
        if not any_out:
            break
    s = 1.0
    for c in range(n):
        a = abs(dx[c])
        if a > max_step[c]:
            s = min(s, max_step[c] / a)
    if ix >= 0:
        norm = np.hypot(dx[ix], dx[iy])
        if norm * s > planar_limit:
            s = planar_limit / norm
    s = collision_scale(cJ, cb, mc, dx, s)
    for c in range(n):
        v = dx[c] * s
        v = min(max(v, box_lo[c]), box_hi[c])
        dx[c] = v if free_in[c] else 0.0
    return condition, iterations, s, m0
