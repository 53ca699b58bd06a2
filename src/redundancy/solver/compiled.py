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
    block,
    cholesky_into,
    cholesky_solve,
    cholesky_solve_into,
    flags,
    gram_into,
    matmul_into,
    matvec_into,
    nonzero_columns,
    solve_lower,
    solve_spd,
    tail,
    vector,
)
from .eigen import extreme_eigenvalues_in, largest_eigenvalue_in

_cholesky_solve = cholesky_solve  # the name the IK kernel imports

__all__ = ["damped_pinv", "solve_step_compiled", "solver_scratch_size"]

LIMIT_TOL = 1e-12
NULL_SPACE_EPS = 1e-9  # as in .step
DUAL_TOL = 1e-15  # as in .step
REPAIR_RHO = 1e-8  # as in .step
REPAIR_REG = 1e-9  # as in .step


@njit(cache=True)
def damped_scratch_size(m: int, k: int) -> int:
    """Floats of the scratch of the damped kernels (``*_in``) for J m × k."""
    return 3 * m * m + 2 * m * k + 5 * m


@njit(cache=True)
def _damped_gram(
    J: np.ndarray, threshold: float, max_damping: float, need_max: bool = True
) -> tuple[np.ndarray, float, float, bool]:
    """J Jᵀ + λ² I (λ² from σ_min as in :mod:`.damping`), σ_min/σ_max, σ_max, and whether J is
    zero; σᵢ² are the eigenvalues of J Jᵀ (:mod:`.eigen`: ``np.linalg.eigvalsh``'s values
    at a fraction of its cost). With fewer nonzero columns than rows σ_min = 0 exactly, so
    λ² = λ_max² and σ_min/σ_max = 0 whatever σ_max is: without ``need_max`` no eigenvalue is
    computed then (the σ_max returned is 0; "zero" is then: no nonzero entry)."""
    m, k = J.shape
    work = np.empty(damped_scratch_size(m, k))
    A, condition, sigma_max, zero = _damped_gram_in(J, threshold, max_damping, need_max, work)
    return A.copy(), condition, sigma_max, zero


@njit(cache=True)
def _damped_gram_in(
    J: np.ndarray, threshold: float, max_damping: float, need_max: bool, work: np.ndarray
) -> tuple[np.ndarray, float, float, bool]:
    """:func:`_damped_gram` in the scratch ``work`` (:func:`damped_scratch_size`; the matrix
    returned is its first m × m floats)."""
    m, k = J.shape
    A = gram_into(J, block(work, 0, m, m), block(work, m * m, k, m))
    condition, sigma_max, zero = _damped_in(
        A, J, threshold, max_damping, need_max, tail(work, m * m)
    )
    return A, condition, sigma_max, zero


@njit(cache=True)
def _damped_in(
    A: np.ndarray,
    J: np.ndarray,
    threshold: float,
    max_damping: float,
    need_max: bool,
    work: np.ndarray,
) -> tuple[float, float, bool]:
    """:func:`_damped_gram` from the Gram matrix ``A`` = J Jᵀ, damped in place (``work``: the
    eigenvalues' scratch, :func:`.eigen.eigen_scratch_size`)."""
    m = A.shape[0]
    columns = nonzero_columns(J)
    if columns >= m:
        w_min, w_max = extreme_eigenvalues_in(A, True, work)  # J Jᵀ: semidefinite
        sigma_min = math.sqrt(max(w_min, 0.0))
    else:  # rank < m: σ_min = 0 exactly, only σ_max to compute (see .damping)
        if not need_max:
            for i in range(m):
                A[i, i] += max_damping * max_damping
            return 0.0, 0.0, columns == 0
        w_max = largest_eigenvalue_in(A, work)
        sigma_min = 0.0
    sigma_max = math.sqrt(max(w_max, 0.0))
    lam = 0.0
    if sigma_min < threshold:
        ratio = sigma_min / threshold
        lam = max_damping * max_damping * (1.0 - ratio * ratio)
    for i in range(m):
        A[i, i] += lam
    condition = sigma_min / sigma_max if sigma_max > 0.0 else 0.0
    return condition, sigma_max, sigma_max == 0.0


@njit(cache=True)
def damped_pinv(
    J: np.ndarray, threshold: float, max_damping: float
) -> tuple[np.ndarray, float, float]:
    """Damped pseudo-inverse (k × m) of ``J`` (m × k), σ_min/σ_max and σ_max (see
    :mod:`.damping`).

    J^# = Jᵀ (J Jᵀ + λ² I)⁻¹ with σᵢ² the eigenvalues of J Jᵀ: the same matrix as
    V diag(σ/(σ² + λ²)) Uᵀ from an SVD (λ² = 0 only when σ_min ≥ ε > 0, i.e. J has full row
    rank, so the Gram matrix is positive definite), at a fraction of an SVD's cost."""
    m, k = J.shape
    P = np.empty((k, m))
    work = np.empty(damped_scratch_size(m, k))
    condition, sigma_max = damped_pinv_in(J, threshold, max_damping, P, work)
    return P, condition, sigma_max


@njit(cache=True)
def damped_pinv_in(
    J: np.ndarray, threshold: float, max_damping: float, P: np.ndarray, work: np.ndarray
) -> tuple[float, float]:
    """:func:`damped_pinv` into ``P`` (k × m), in the scratch ``work``
    (:func:`damped_scratch_size`). Returns σ_min/σ_max and σ_max."""
    m, k = J.shape
    A, condition, sigma_max, zero = _damped_gram_in(J, threshold, max_damping, True, work)
    if zero:
        P[:, :] = 0.0
        return 0.0, 0.0
    X = block(work, m * m, m, k)
    X[:, :] = J
    cholesky_solve_into(A, X, block(work, m * m + m * k, m, m))
    for c in range(k):
        for i in range(m):
            P[c, i] = X[i, c]
    return condition, sigma_max


@njit(cache=True)
def damped_solve(
    J: np.ndarray, e: np.ndarray, threshold: float, max_damping: float
) -> tuple[np.ndarray, float, float]:
    """J^# e without forming J^# (see :func:`damped_pinv`)."""
    m, k = J.shape
    y = np.empty(k)
    work = np.empty(damped_scratch_size(m, k))
    condition, sigma_max = damped_solve_in(J, e, threshold, max_damping, y, work)
    return y, condition, sigma_max


@njit(cache=True)
def damped_solve_in(
    J: np.ndarray,
    e: np.ndarray,
    threshold: float,
    max_damping: float,
    y: np.ndarray,
    work: np.ndarray,
) -> tuple[float, float]:
    """:func:`damped_solve` into ``y`` (k), in the scratch ``work``
    (:func:`damped_scratch_size`). Returns σ_min/σ_max and σ_max."""
    A, condition, sigma_max, zero = _damped_gram_in(J, threshold, max_damping, True, work)
    y[:] = 0.0
    if zero:
        return 0.0, 0.0
    m, k = J.shape
    z = vector(work, m * m, m)
    solve_spd(A, e, m, block(work, m * m + m, m, m), z)
    for i in range(m):  # Jᵀ z, by rows of J
        f = z[i]
        for c in range(k):
            y[c] += f * J[i, c]
    return condition, sigma_max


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
def dual_multipliers(H: np.ndarray, e0: np.ndarray) -> np.ndarray:
    """λ ≥ 0 minimising ½λᵀHλ − e₀ᵀλ (see :func:`.step.dual_multipliers`: the same exact
    active set, in the same order; level 0's multipliers with H = J₀J₀ᵀ + μI)."""
    m = e0.shape[0]
    lam = np.empty(m)
    dual_multipliers_in(H, e0, lam, np.empty(2 * m * m + 5 * m))
    return lam


@njit(cache=True)
def dual_multipliers_in(H: np.ndarray, e0: np.ndarray, lam: np.ndarray, work: np.ndarray) -> None:
    """:func:`dual_multipliers` into ``lam`` (m), in the scratch ``work`` (2m² + 5m floats)."""
    m = e0.shape[0]
    lam[:] = 0.0
    if m == 0 or not np.max(e0) > DUAL_TOL:  # λ = 0 is optimal (the active set below: too)
        return
    L = block(work, 0, m, m)
    x = vector(work, m * m, m)
    solve_spd(H, e0, m, L, x)
    positive = True
    for i in range(m):
        if not x[i] > 0.0:
            positive = False
    if positive:
        lam[:] = x
        return
    o = m * m + m
    free = flags(work, o, m)
    free[:] = 0
    idx = flags(work, o + m, m)
    es = vector(work, o + 2 * m, m)
    z = vector(work, o + 3 * m, m)
    Hs = block(work, o + 4 * m, m, m)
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
        free[j] = 1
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
            block_row = -1
            for r in range(p):
                i = idx[r]
                if z[i] <= 0.0:
                    ratio = lam[i] / (lam[i] - z[i]) if lam[i] > z[i] else 0.0
                    if ratio < alpha or block_row < 0:
                        alpha = ratio
                        block_row = i
            for i in range(m):
                lam[i] = lam[i] + alpha * (z[i] - lam[i])
            for r in range(p):
                i = idx[r]
                if i == block_row or lam[i] <= DUAL_TOL:
                    free[i] = 0
                    lam[i] = 0.0


@njit(cache=True)
def repaired_in(
    y: np.ndarray,
    J0: np.ndarray,
    G0: np.ndarray,
    reached: np.ndarray,
    J1: np.ndarray,
    thr: float,
    lmax: float,
    out: np.ndarray,
    work: np.ndarray,
) -> None:
    """``out`` ← y with J₀ y ≥ ``reached``: the smallest correction kept out of level 1 where
    a way exists (see :func:`.step.repaired`); ``G0`` = J₀J₀ᵀ. With P = I − K₁ᵀK₁
    (K₁ = L⁻¹J₁, L Lᵀ = J₁J₁ᵀ + ρI) and M = K₁J₀ᵀ: H = J₀PJ₀ᵀ = G₀ − MᵀM and
    δ = PJ₀ᵀν = J₀ᵀν − K₁ᵀMν, products of rank m₁ instead of k × k ones. In the scratch
    ``work``."""
    m0, k = J0.shape
    m1 = J1.shape[0]
    g = matvec_into(J0, y, vector(work, 0, m0))
    worst = -np.inf
    for i in range(m0):
        g[i] = reached[i] - g[i]
        worst = max(worst, g[i])
    out[:] = y
    if not worst > LIMIT_TOL:
        return
    o = m0
    H = block(work, o, m0, m0)
    H[:, :] = G0
    o += m0 * m0
    K1 = block(work, o, m1, k)
    o += m1 * k
    M = block(work, o, m1, m0)
    o += m1 * m0
    L = block(work, o, m1, m1)
    o += m1 * m1
    nu = vector(work, o, m0)
    w = vector(work, o + m0, m1)
    rest = tail(work, o + m0 + m1)
    if m1 > 0:
        G, _, _, _ = _damped_gram_in(J1, thr, lmax, True, rest)  # J₁J₁ᵀ + λ²I
        for i in range(m1):
            G[i, i] += REPAIR_RHO
        cholesky_into(G, L)
        K1[:, :] = J1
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
    dual_multipliers_in(H, g, nu, rest)
    for i in range(m0):
        if nu[i] != 0.0:
            for c in range(k):
                out[c] += J0[i, c] * nu[i]
    if m1 > 0:
        matvec_into(M, nu, w)
        for r in range(m1):
            for c in range(k):
                out[c] -= K1[r, c] * w[r]


@njit(cache=True)
def _gram_null_space_in(
    G: np.ndarray, J: np.ndarray, N: np.ndarray, work: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """N (k × k) ← I − Jᵀ G⁻¹ J (J m × k, G = J Jᵀ + λ²I = L Lᵀ its damped Gram matrix) by the
    rank-m formula N = I − KᵀK with K = L⁻¹J (one triangular solve, half the product by
    symmetry), without forming the pseudo-inverse Jᵀ G⁻¹ (k × m) nor a k × k × m product
    with it. Returns K and L (in ``work``, m² + m k floats)."""
    m, k = J.shape
    L = cholesky_into(G, block(work, 0, m, m))
    K = block(work, m * m, m, k)
    K[:, :] = J
    solve_lower(L, K)
    N[:, :] = 0.0
    for r in range(m):  # −Σᵣ KᵣᵢKᵣⱼ, the innermost loop over independent entries
        for i in range(k):
            f = K[r, i]
            for j in range(i + 1):
                N[i, j] -= f * K[r, j]
    for i in range(k):
        for j in range(i):
            N[j, i] = N[i, j]
        N[i, i] += 1.0
    return K, L


@njit(cache=True)
def _frobenius(A: np.ndarray) -> float:
    s = 0.0
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            s += A[i, j] * A[i, j]
    return math.sqrt(s)


@njit(cache=True)
def _add_product(y: np.ndarray, N: np.ndarray, z: np.ndarray, t: np.ndarray) -> None:
    """y ← y + N z (``t`` k: N z, formed first as the reference does)."""
    matvec_into(N, z, t)
    for c in range(y.shape[0]):
        y[c] = y[c] + t[c]


@njit(cache=True)
def _residual(e: np.ndarray, J: np.ndarray, y: np.ndarray, out: np.ndarray) -> np.ndarray:
    """``out`` ← e − J y."""
    matvec_into(J, y, out)
    for i in range(e.shape[0]):
        out[i] = e[i] - out[i]
    return out


@njit(cache=True)
def _project_level(
    Jl: np.ndarray,
    el: np.ndarray,
    y: np.ndarray,
    N: np.ndarray,
    thr: float,
    lmax: float,
    scratch: np.ndarray,
) -> tuple[np.ndarray, float]:
    """A level solved in the null space ``N`` of the ones above: y ← y + N (Jl N)^# (el − Jl y),
    and the null space N (I − (Jl N)^# Jl N), returned (in ``scratch``, as every temporary;
    ``N`` itself is not changed). Returns the new null space and the level's condition."""
    m, k = Jl.shape
    A = matmul_into(Jl, N, block(scratch, 0, m, k))
    o = m * k
    P = block(scratch, o, k, m)
    o += k * m
    T = block(scratch, o, k, k)
    o += k * k
    N_next = block(scratch, o, k, k)
    o += k * k
    u = vector(scratch, o, m)
    v = vector(scratch, o + m, k)
    t = vector(scratch, o + m + k, k)
    rest = tail(scratch, o + m + 2 * k)
    condition, _ = damped_pinv_in(A, thr, lmax, P, rest)
    matvec_into(P, _residual(el, Jl, y, u), v)
    _add_product(y, N, v, t)
    matmul_into(P, A, T)
    for i in range(k):
        for j in range(k):
            T[i, j] = (1.0 if i == j else 0.0) - T[i, j]
    matmul_into(N, T, N_next)
    return N_next, condition


@njit(cache=True)
def three_level_scratch_size(r: int, k: int) -> int:
    """Floats of the scratch of :func:`_three_level_in` for up to ``r`` rows a level and
    ``k`` columns (a bound: every nested temporary, the deepest chain of calls)."""
    local = 2 * r * r + 6 * r + 2 * k * k + r * k + 3 * k
    project = 2 * r * k + 2 * k * k + r + 2 * k
    deepest = max(damped_scratch_size(r, k) + r * r + r * k, 2 * r * r + 5 * r)
    repair = r + 3 * r * r + r * k + 2 * r
    return local + project + repair + deepest + r * r


@njit(cache=True)
def _three_level_in(
    J0: np.ndarray,
    e0: np.ndarray,
    pinned: np.ndarray,
    J1: np.ndarray,
    e1: np.ndarray,
    J2: np.ndarray,
    e2: np.ndarray,
    thr: float,
    lmax: float,
    y_out: np.ndarray,
    held: np.ndarray,
    work: np.ndarray,
) -> float:
    """Level 0 (the collision rows of the set, non-empty: the ones that bind at level 0 alone,
    then the ``pinned`` others in their null space) above levels 1 and 2 (see
    :func:`.step._solve_three`). Writes y into ``y_out`` (k) and the rows held as equalities
    into ``held`` (m0 flags); returns the condition. Every temporary in ``work``
    (:func:`three_level_scratch_size`).

    The same formulation as the reference, computed for a small level 0: every null space of a
    damped Gram matrix G = J Jᵀ + λ²I by the rank-m formula of :func:`_gram_null_space_in`,
    and when no row binds at level 0 alone (λ = 0: y₀ = 0) and every row is pinned, level 0b's
    step y = Jᵀ G⁻¹ (e − J y₀) from the same factor (G = level 0's H)."""
    m0, k = J0.shape
    o = 0
    G0 = block(work, o, m0, m0)
    o += m0 * m0
    H = block(work, o, m0, m0)
    o += m0 * m0
    lam = vector(work, o, m0)
    alone = vector(work, o + m0, m0)
    reached = vector(work, o + 2 * m0, m0)
    o_u = o + 3 * m0
    u = vector(work, o_u, m0)
    binding = flags(work, o + 4 * m0, m0)
    second = flags(work, o + 5 * m0, m0)
    o += 6 * m0
    N = block(work, o, k, k)
    o += k * k
    T = block(work, o, k, k)
    o += k * k
    o_rows = o  # room for m0 rows of J0 (the binding or the pinned ones)
    o += m0 * k
    z = vector(work, o, k)
    t = vector(work, o + k, k)
    y = vector(work, o + 2 * k, k)
    rest = tail(work, o + 3 * k)
    gram_into(J0, G0, block(rest, 0, k, m0))
    H[:, :] = G0
    full_condition, _, _ = _damped_in(H, J0, thr, lmax, False, rest)  # no σ_max needed
    dual_multipliers_in(H, e0, lam, rest)
    y[:] = 0.0  # J₀ᵀ λ
    for i in range(m0):
        f = lam[i]
        for c in range(k):
            y[c] += J0[i, c] * f
    matvec_into(J0, y, alone)
    for i in range(m0):
        alone[i] = min(e0[i], alone[i])  # what level 0 alone reached (see .step)
        binding[i] = 1 if lam[i] > 0.0 else 0
        second[i] = 1 if pinned[i] != 0 and binding[i] == 0 else 0
    n_bind = 0
    n_second = 0
    for i in range(m0):
        held[i] = 0
        if binding[i]:
            n_bind += 1
            held[i] = 1
        elif second[i]:
            n_second += 1
            held[i] = 1
    N[:, :] = 0.0
    for i in range(k):
        N[i, i] = 1.0
    condition = 1.0
    if n_bind == m0:
        _gram_null_space_in(H, J0, N, rest)
        condition = full_condition
    elif n_bind > 0:
        Ja = block(work, o_rows, n_bind, k)
        ra = 0
        for i in range(m0):
            if lam[i] > 0.0:
                Ja[ra] = J0[i]
                ra += 1
        Ga, condition, _, zero = _damped_gram_in(Ja, thr, lmax, True, rest)
        if not zero:
            _gram_null_space_in(Ga, Ja, N, tail(rest, n_bind * n_bind))
    if n_second > 0:
        if n_bind == 0 and n_second == m0:  # Jb = J0: its damped Gram matrix is H
            K, L = _gram_null_space_in(H, J0, N, rest)
            _residual(e0, J0, y, u)
            solve_lower(L, block(work, o_u, m0, 1))
            z[:] = 0.0  # Kᵀ u
            for i in range(m0):
                f = u[i]
                for c in range(k):
                    z[c] += K[i, c] * f
            for c in range(k):
                y[c] = y[c] + z[c]
        else:
            Jsec = block(work, o_rows, n_second, k)
            eb = vector(rest, 0, n_second)
            rb = 0
            for i in range(m0):
                if second[i]:
                    Jsec[rb] = J0[i]
                    eb[rb] = e0[i]
                    rb += 1
            if n_bind == 0:  # N = I: no products with it
                Pb = block(rest, n_second, k, n_second)
                ub = vector(rest, n_second + k * n_second, n_second)
                damped_pinv_in(Jsec, thr, lmax, Pb, tail(rest, 2 * n_second + k * n_second))
                matvec_into(Pb, _residual(eb, Jsec, y, ub), z)
                for c in range(k):
                    y[c] = y[c] + z[c]
                matmul_into(Pb, Jsec, T)
                for i in range(k):
                    for j in range(k):
                        N[i, j] = N[i, j] - T[i, j]
            else:
                N_next, _ = _project_level(Jsec, eb, y, N, thr, lmax, tail(rest, n_second))
                N[:, :] = N_next
    matvec_into(J0, y, reached)
    for i in range(m0):  # level 0b's compromise, at least alone inside
        reached[i] = min(e0[i], reached[i])
        if e0[i] > 0.0:
            reached[i] = max(reached[i], alone[i])
    if J1.shape[0] > 0:
        N_next, c1 = _project_level(J1, e1, y, N, thr, lmax, rest)
        N[:, :] = N_next
        condition = min(condition, c1)
    if J2.shape[0] > 0:
        m2 = J2.shape[0]
        A = matmul_into(J2, N, block(rest, 0, m2, k))
        r2 = _residual(e2, J2, y, vector(rest, m2 * k, m2))
        c2, projected = damped_solve_in(A, r2, thr, lmax, z, tail(rest, m2 * k + m2))
        _add_product(y, N, z, t)
        if projected <= NULL_SPACE_EPS * _frobenius(J2):
            c2 = 0.0
        condition = min(condition, c2)
    repaired_in(y, J0, G0, reached, J1, thr, lmax, y_out, rest)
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
    strict rows, ``m2`` level-2 rows, ``mc`` collision rows and ``n_sw`` swivel limits."""
    r1 = m1 + n_sw
    own = 11 * n + n_sw + (2 * n + 2) * r1 + (n + 1) * m2 + (n + 8) * mc
    return own + three_level_scratch_size(max(r1, m2, mc), n)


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
            condition = _three_level_in(
                J0, e0, pin0, J1, e1, J2, e2, threshold, max_damping, yk, held, rest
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
