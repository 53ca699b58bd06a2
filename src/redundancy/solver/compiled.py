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

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .dense import (
    cholesky,
    cholesky_solve,
    gram,
    matmul,
    matvec,
    nonzero_columns,
    solve_lower,
    solve_spd,
)
from .eigen import extreme_eigenvalues, largest_eigenvalue

_cholesky_solve = cholesky_solve  # the name the IK kernel imports

__all__ = ["damped_pinv", "solve_step_compiled"]

LIMIT_TOL = 1e-12
NULL_SPACE_EPS = 1e-9  # as in .step
DUAL_TOL = 1e-15  # as in .step
REPAIR_RHO = 1e-8  # as in .step
REPAIR_REG = 1e-9  # as in .step


@njit(cache=True)
def _damped_gram(
    J: np.ndarray, threshold: float, max_damping: float, need_max: bool = True
) -> tuple[np.ndarray, float, float, bool]:
    """J Jᵀ + λ² I (λ² from σ_min as in :mod:`.damping`), σ_min/σ_max, σ_max, and whether J is
    zero; σᵢ² are the eigenvalues of J Jᵀ (:mod:`.eigen`: ``np.linalg.eigvalsh``'s values
    at a fraction of its cost). With fewer nonzero columns than rows σ_min = 0 exactly, so
    λ² = λ_max² and σ_min/σ_max = 0 whatever σ_max is: without ``need_max`` no eigenvalue is
    computed then (the σ_max returned is 0; "zero" is then: no nonzero entry)."""
    return _damped(gram(J), J, threshold, max_damping, need_max)


@njit(cache=True)
def _damped(
    A: np.ndarray, J: np.ndarray, threshold: float, max_damping: float, need_max: bool
) -> tuple[np.ndarray, float, float, bool]:
    """:func:`_damped_gram` from the Gram matrix ``A`` = J Jᵀ, damped in place."""
    m = A.shape[0]
    columns = nonzero_columns(J)
    if columns >= m:
        w_min, w_max = extreme_eigenvalues(A, True)  # J Jᵀ: semidefinite
        sigma_min = math.sqrt(max(w_min, 0.0))
    else:  # rank < m: σ_min = 0 exactly, only σ_max to compute (see .damping)
        if not need_max:
            for i in range(m):
                A[i, i] += max_damping * max_damping
            return A, 0.0, 0.0, columns == 0
        w_max = largest_eigenvalue(A)
        sigma_min = 0.0
    sigma_max = math.sqrt(max(w_max, 0.0))
    lam = 0.0
    if sigma_min < threshold:
        ratio = sigma_min / threshold
        lam = max_damping * max_damping * (1.0 - ratio * ratio)
    for i in range(m):
        A[i, i] += lam
    condition = sigma_min / sigma_max if sigma_max > 0.0 else 0.0
    return A, condition, sigma_max, sigma_max == 0.0


@njit(cache=True)
def damped_pinv(
    J: np.ndarray, threshold: float, max_damping: float
) -> tuple[np.ndarray, float, float]:
    """Damped pseudo-inverse (k × m) of ``J`` (m × k), σ_min/σ_max and σ_max (see
    :mod:`.damping`).

    J^# = Jᵀ (J Jᵀ + λ² I)⁻¹ with σᵢ² the eigenvalues of J Jᵀ: the same matrix as
    V diag(σ/(σ² + λ²)) Uᵀ from an SVD (λ² = 0 only when σ_min ≥ ε > 0, i.e. J has full row
    rank, so the Gram matrix is positive definite), at a fraction of an SVD's cost."""
    A, condition, sigma_max, zero = _damped_gram(J, threshold, max_damping)
    if zero:
        return np.zeros((J.shape[1], J.shape[0])), 0.0, 0.0
    return cholesky_solve(A, J).T.copy(), condition, sigma_max


@njit(cache=True)
def damped_solve(
    J: np.ndarray, e: np.ndarray, threshold: float, max_damping: float
) -> tuple[np.ndarray, float, float]:
    """J^# e without forming J^# (see :func:`damped_pinv`)."""
    A, condition, sigma_max, zero = _damped_gram(J, threshold, max_damping)
    if zero:
        return np.zeros(J.shape[1]), 0.0, 0.0
    m, k = J.shape
    z = np.empty(m)
    solve_spd(A, e, m, np.empty((m, m)), z)
    y = np.zeros(k)  # Jᵀ z, by rows of J
    for i in range(m):
        f = z[i]
        for c in range(k):
            y[c] += f * J[i, c]
    return y, condition, sigma_max


@njit(cache=True)
def _two_level(
    J1: np.ndarray, e1: np.ndarray, J2: np.ndarray, e2: np.ndarray, thr: float, lmax: float
) -> tuple[np.ndarray, float]:
    k = J1.shape[1]
    if J1.shape[0] == 0:  # one level: no projection needed
        if J2.shape[0] == 0:
            return np.zeros(k), 1.0
        y2, c2, _ = damped_solve(J2, e2, thr, lmax)
        return y2, c2
    P1, condition, _ = damped_pinv(J1, thr, lmax)
    y = P1 @ e1
    if J2.shape[0] > 0:
        N = np.eye(k) - P1 @ J1
        J2N = J2 @ N
        z, c2, projected = damped_solve(J2N, e2 - J2 @ y, thr, lmax)
        y = y + N @ z
        if projected <= NULL_SPACE_EPS * np.linalg.norm(J2):
            c2 = 0.0
        condition = min(condition, c2)
    return y, condition


@njit(cache=True)
def dual_multipliers(H: np.ndarray, e0: np.ndarray) -> np.ndarray:
    """λ ≥ 0 minimising ½λᵀHλ − e₀ᵀλ (see :func:`.step.dual_multipliers`: the same exact
    active set, in the same order; level 0's multipliers with H = J₀J₀ᵀ + μI). Every work
    array is allocated once, before the loops."""
    m = e0.shape[0]
    lam = np.zeros(m)
    if m == 0 or not np.max(e0) > DUAL_TOL:  # λ = 0 is optimal (the active set below: too)
        return lam
    L = np.empty((m, m))
    x = np.empty(m)
    solve_spd(H, e0, m, L, x)
    positive = True
    for i in range(m):
        if not x[i] > 0.0:
            positive = False
    if positive:
        return x
    free = np.zeros(m, dtype=np.bool_)
    idx = np.empty(m, dtype=np.int64)
    Hs = np.empty((m, m))
    es = np.empty(m)
    z = np.empty(m)
    for _ in range(3 * m + 1):
        best = -np.inf
        j = -1
        for i in range(m):
            if not free[i]:
                w = e0[i]
                for c in range(m):
                    w -= H[i, c] * lam[c]
                if w > best:
                    best = w
                    j = i
        if j < 0 or best <= DUAL_TOL:
            break
        free[j] = True
        for _ in range(3 * m + 1):
            p = 0
            for i in range(m):
                if free[i]:
                    idx[p] = i
                    p += 1
            for r in range(p):
                es[r] = e0[idx[r]]
                for c in range(p):
                    Hs[r, c] = H[idx[r], idx[c]]
            solve_spd(Hs, es, p, L, x)
            z[:] = 0.0
            positive = True
            for r in range(p):
                z[idx[r]] = x[r]
                if not x[r] > 0.0:
                    positive = False
            if positive:
                lam[:] = z
                break
            alpha = 1.0
            block = -1
            for r in range(p):
                i = idx[r]
                if z[i] <= 0.0:
                    ratio = lam[i] / (lam[i] - z[i]) if lam[i] > z[i] else 0.0
                    if ratio < alpha or block < 0:
                        alpha = ratio
                        block = i
            for i in range(m):
                lam[i] = lam[i] + alpha * (z[i] - lam[i])
            for r in range(p):
                i = idx[r]
                if i == block or lam[i] <= DUAL_TOL:
                    free[i] = False
                    lam[i] = 0.0
    return lam


@njit(cache=True)
def repaired(
    y: np.ndarray,
    J0: np.ndarray,
    G0: np.ndarray,
    reached: np.ndarray,
    J1: np.ndarray,
    thr: float,
    lmax: float,
) -> np.ndarray:
    """y with J₀ y ≥ ``reached``: the smallest correction kept out of level 1 where a way
    exists (see :func:`.step.repaired`); ``G0`` = J₀J₀ᵀ. With P = I − K₁ᵀK₁ (K₁ = L⁻¹J₁,
    L Lᵀ = J₁J₁ᵀ + ρI) and M = K₁J₀ᵀ: H = J₀PJ₀ᵀ = G₀ − MᵀM and δ = PJ₀ᵀν = J₀ᵀν − K₁ᵀMν,
    products of rank m₁ instead of k × k ones."""
    m0, k = J0.shape
    g = reached - matvec(J0, y)
    worst = -np.inf
    for i in range(m0):
        worst = max(worst, g[i])
    if not worst > LIMIT_TOL:
        return y
    H = G0.copy()
    m1 = J1.shape[0]
    K1 = np.zeros((m1, k))
    M = np.zeros((m1, m0))
    if m1 > 0:
        G, _, _, _ = _damped_gram(J1, thr, lmax)  # J₁J₁ᵀ + λ²I
        for i in range(m1):
            G[i, i] += REPAIR_RHO
        L = cholesky(G)
        K1[:] = J1
        solve_lower(L, K1)
        for r in range(m1):
            for i in range(m0):
                v = 0.0
                for c in range(k):
                    v += K1[r, c] * J0[i, c]
                M[r, i] = v
        for i in range(m0):
            for j in range(i + 1):
                v = 0.0
                for r in range(m1):
                    v += M[r, i] * M[r, j]
                H[i, j] -= v
                if j < i:
                    H[j, i] -= v
    top = 1e-300
    for i in range(m0):
        top = max(top, H[i, i])
    for i in range(m0):
        H[i, i] += REPAIR_REG * top
    nu = dual_multipliers(H, g)
    out = y.copy()
    for i in range(m0):
        if nu[i] != 0.0:
            for c in range(k):
                out[c] += J0[i, c] * nu[i]
    if m1 > 0:
        w = matvec(M, nu)
        for r in range(m1):
            for c in range(k):
                out[c] -= K1[r, c] * w[r]
    return out


@njit(cache=True)
def _gram_null_space(G: np.ndarray, J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """N = I − Jᵀ G⁻¹ J (k × k; J m × k, G = J Jᵀ + λ²I = L Lᵀ its damped Gram matrix) by the
    rank-m formula N = I − KᵀK with K = L⁻¹J (one triangular solve, half the product by
    symmetry), without forming the pseudo-inverse Jᵀ G⁻¹ (k × m) nor a k × k × m product
    with it. Returns N, K and L."""
    m, k = J.shape
    L = cholesky(G)
    K = J.copy()
    solve_lower(L, K)
    N = np.zeros((k, k))
    for r in range(m):  # −Σᵣ KᵣᵢKᵣⱼ, the innermost loop over independent entries
        for i in range(k):
            f = K[r, i]
            for j in range(i + 1):
                N[i, j] -= f * K[r, j]
    for i in range(k):
        for j in range(i):
            N[j, i] = N[i, j]
        N[i, i] += 1.0
    return N, K, L


@njit(cache=True)
def _three_level(
    J0: np.ndarray,
    e0: np.ndarray,
    pinned: np.ndarray,
    J1: np.ndarray,
    e1: np.ndarray,
    J2: np.ndarray,
    e2: np.ndarray,
    thr: float,
    lmax: float,
) -> tuple[np.ndarray, float, np.ndarray]:
    """Level 0 (the collision rows of the set, non-empty: the ones that bind at level 0 alone,
    then the ``pinned`` others in their null space) above levels 1 and 2 (see
    :func:`.step._solve_three`). Returns y, the condition and the rows held as equalities.

    The same formulation as the reference, computed for a small level 0: every null space of a
    damped Gram matrix G = J Jᵀ + λ²I by the rank-m formula of :func:`_gram_null_space`, and
    when no row binds at level 0 alone (λ = 0: y₀ = 0) and every row is pinned, level 0b's
    step y = Jᵀ G⁻¹ (e − J y₀) from the same factor (G = level 0's H)."""
    m0, k = J0.shape
    G0 = gram(J0)
    H, full_condition, _, _ = _damped(G0.copy(), J0, thr, lmax, False)  # no σ_max needed
    lam = dual_multipliers(H, e0)
    y = matvec(J0.T.copy(), lam)
    alone = np.minimum(e0, matvec(J0, y))  # what level 0 alone reached (see .step)
    binding = np.zeros(m0, dtype=np.bool_)
    second = np.zeros(m0, dtype=np.bool_)
    for i in range(m0):
        binding[i] = lam[i] > 0.0
        second[i] = pinned[i] and not binding[i]
    held = np.zeros(m0, dtype=np.bool_)
    n_bind = 0
    n_second = 0
    for i in range(m0):
        if binding[i]:
            n_bind += 1
            held[i] = True
        elif second[i]:
            n_second += 1
            held[i] = True
    N = np.eye(k)
    condition = 1.0
    if n_bind == m0:
        N, _, _ = _gram_null_space(H, J0)
        condition = full_condition
    elif n_bind > 0:
        Ja = np.empty((n_bind, k))
        ra = 0
        for i in range(m0):
            if lam[i] > 0.0:
                Ja[ra] = J0[i]
                ra += 1
        Ga, condition, _, zero = _damped_gram(Ja, thr, lmax)
        if not zero:
            N, _, _ = _gram_null_space(Ga, Ja)
    if n_second > 0:
        if n_bind == 0 and n_second == m0:  # Jb = J0: its damped Gram matrix is H
            N, K, L = _gram_null_space(H, J0)
            u = (e0 - matvec(J0, y)).reshape((m0, 1))
            solve_lower(L, u)
            y = y + matvec(K.T.copy(), u.reshape(m0))
        else:
            Jb = np.empty((n_second, k))
            eb = np.empty(n_second)
            rb = 0
            for i in range(m0):
                if second[i]:
                    Jb[rb] = J0[i]
                    eb[rb] = e0[i]
                    rb += 1
            if n_bind == 0:  # N = I: no products with it
                Pb, _, _ = damped_pinv(Jb, thr, lmax)
                y = y + matvec(Pb, eb - matvec(Jb, y))
                N = N - matmul(Pb, Jb)
            else:
                A = matmul(Jb, N)
                Pb, _, _ = damped_pinv(A, thr, lmax)
                y = y + matvec(N, matvec(Pb, eb - matvec(Jb, y)))
                N = matmul(N, np.eye(k) - matmul(Pb, A))
    reached = np.minimum(e0, matvec(J0, y))  # level 0b's compromise, at least alone inside
    for i in range(m0):
        if e0[i] > 0.0:
            reached[i] = max(reached[i], alone[i])
    if J1.shape[0] > 0:
        A = matmul(J1, N)
        P1, c1, _ = damped_pinv(A, thr, lmax)
        y = y + matvec(N, matvec(P1, e1 - matvec(J1, y)))
        N = matmul(N, np.eye(k) - matmul(P1, A))
        condition = min(condition, c1)
    if J2.shape[0] > 0:
        A = matmul(J2, N)
        z, c2, projected = damped_solve(A, e2 - matvec(J2, y), thr, lmax)
        y = y + matvec(N, z)
        if projected <= NULL_SPACE_EPS * np.linalg.norm(J2):
            c2 = 0.0
        condition = min(condition, c2)
    y = repaired(y, J0, G0, reached, J1, thr, lmax)
    return y, condition, held


@njit(cache=True)
def collision_scale(cJ: np.ndarray, cb: np.ndarray, mc: int, dx: np.ndarray, s: float) -> float:
    """The largest factor ≤ ``s`` with factor · J Δx ≥ min(b, 0) for every collision row."""
    for i in range(mc):
        rate = np.dot(cJ[i], dx) * s
        bound = min(cb[i], 0.0)
        if rate < bound - LIMIT_TOL:
            s = max(0.0, s * bound / rate) if rate < 0 else 0.0
    return s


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
) -> tuple[float, int, float, int]:
    """One step (see :func:`redundancy.solver.solve_step`); writes Δx into ``dx``.
    ``preferred`` is the preferred step p of :mod:`.limit_avoidance` (zeros: none). ``cJ``,
    ``cb``: the first ``mc`` rows are the collision inequalities J Δx ≥ b.
    Returns (condition, iterations, velocity scale, collision rows at level 0)."""
    n = x.shape[0]
    free = free_in.copy()
    fixed = np.zeros(n)
    lo_step = lower - x
    hi_step = upper - x
    box_lo = np.maximum(-max_step, np.minimum(lo_step, max_step))
    box_hi = np.minimum(max_step, np.maximum(hi_step, -max_step))
    n_sw = sw_val.shape[0]
    constrained = np.zeros(n_sw, dtype=np.bool_)
    extra = 0
    J1full = np.zeros((m1 + n_sw, n))
    e1full = np.zeros(m1 + n_sw)
    J1full[:m1] = sJ[:m1]
    e1full[:m1] = se[:m1]
    condition = 1.0
    iterations = 0
    dx[:] = 0.0
    in0 = np.zeros(mc, dtype=np.bool_)
    order0 = np.zeros(mc, dtype=np.int64)  # level-0 rows in the order they joined
    pinned = np.zeros(mc, dtype=np.bool_)  # ... held as equalities below the binding ones
    m0 = 0
    for it in range(1, max_iterations + 1):
        iterations = it
        cols = np.flatnonzero(free)
        k = cols.shape[0]
        rows1 = m1 + extra
        scale = np.empty(k)
        start = fixed.copy()  # locked steps, and the preferred step of the free coordinates
        for c in range(k):
            scale[c] = 1.0 / np.sqrt(weights[cols[c]])
            if free_in[cols[c]]:
                start[cols[c]] += preferred[cols[c]]
        J1 = np.empty((rows1, k))
        e1 = e1full[:rows1] - J1full[:rows1] @ start
        J2 = np.empty((m2, k))
        e2 = te[:m2] - tJ[:m2] @ start
        for c in range(k):
            col = cols[c]
            for r in range(rows1):
                J1[r, c] = J1full[r, col] * scale[c]
            for r in range(m2):
                J2[r, c] = tJ[r, col] * scale[c]
        bound = np.zeros(mc, dtype=np.bool_)
        if k > 0 and m0 > 0:
            J0 = np.empty((m0, k))
            e0 = np.empty(m0)
            pin0 = np.empty(m0, dtype=np.bool_)
            for r in range(m0):
                row = order0[r]
                e0[r] = cb[row] - np.dot(cJ[row], start)
                pin0[r] = pinned[row]
                for c in range(k):
                    J0[r, c] = cJ[row, cols[c]] * scale[c]
            y, condition, held = _three_level(J0, e0, pin0, J1, e1, J2, e2, threshold, max_damping)
            for r in range(m0):
                bound[order0[r]] = held[r]
        elif k > 0:
            y, condition = _two_level(J1, e1, J2, e2, threshold, max_damping)
        else:
            y = np.zeros(0)
            condition = 0.0
        dx[:] = start
        for c in range(k):
            dx[cols[c]] += y[c] * scale[c]
        # collision rows the step violates join the set; the ones that bind the smallest
        # correction of the step in level 0's null space are pinned (see .step)
        nv = 0
        violated = np.empty(mc, dtype=np.int64)
        for i in range(mc):
            if not bound[i] and not pinned[i] and np.dot(cJ[i], dx) < cb[i] - LIMIT_TOL:
                violated[nv] = i
                nv += 1
        if nv > 0:
            for r in range(nv):
                row = violated[r]
                if not in0[row]:
                    in0[row] = True
                    order0[m0] = row
                    m0 += 1
                pinned[row] = True
            continue
        crossed = False
        for i in range(n_sw):
            if not sw_on[i] or constrained[i]:
                continue
            predicted = sw_val[i] + np.dot(sw_jac[i], dx)
            if predicted > sw_hi[i] or predicted < sw_lo[i]:
                bound = sw_hi[i] if predicted > sw_hi[i] else sw_lo[i]
                J1full[m1 + extra] = sw_jac[i]
                e1full[m1 + extra] = bound - sw_val[i]
                extra += 1
                constrained[i] = True
                crossed = True
        if crossed:
            continue
        any_out = False
        for c in range(n):
            if free[c] and (dx[c] < lo_step[c] - LIMIT_TOL or dx[c] > hi_step[c] + LIMIT_TOL):
                fixed[c] = min(max(dx[c], box_lo[c]), box_hi[c])
                free[c] = False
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
