"""Level 0 of the compiled solver (:mod:`.compiled`, numba): the collision rows' dual
multipliers, the three-level solve below them and the repair (see :func:`.step._solve_three`;
docs/algorithms.md §14). Every temporary from the scratch the caller gives
(:func:`three_level_scratch_size`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .damped_ls import (
    _add_product,
    _damped_gram_in,
    _damped_in,
    _frobenius,
    _project_level,
    _residual,
    damped_pinv_in,
    damped_scratch_size,
    damped_solve_in,
)
from .dense import (
    block,
    cholesky_into,
    flags,
    gram_into,
    matmul_into,
    matvec_into,
    solve_lower,
    solve_spd,
    tail,
    vector,
)
from .step import DUAL_TOL, LIMIT_TOL, NULL_SPACE_EPS, REPAIR_REG, REPAIR_RHO  # one declaration

__all__ = ["dual_multipliers", "dual_multipliers_in", "three_level_scratch_size"]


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
