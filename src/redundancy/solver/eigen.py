"""The smallest and largest eigenvalue of a small symmetric matrix, compiled (numba).

The damped least squares of :mod:`.compiled` needs σ_min² and σ_max² of a task Jacobian J, the
extreme eigenvalues of its Gram matrix J Jᵀ (m × m, m ≤ a few dozen). ``np.linalg.eigvalsh``
under numba goes through LAPACK's ``dsyevd`` with its workspace query, copies and checks: about
13 µs for m = 14 on the project's machine, a fifth of a whole control cycle, and it computes
every eigenvalue. Here:

1. Householder reduction to a symmetric tridiagonal T (backward stable: the eigenvalues of T
   are those of A + E, ‖E‖ = O(ε‖A‖), as in LAPACK's ``dsytrd``);
2. each extreme eigenvalue of T by Laguerre's iteration on det(T − xI) from its Gershgorin
   bound: left of every eigenvalue the LDLᵀ pivots of T − xI are positive and give p'/p and
   p''/p by a three-term recurrence; Laguerre's step then never passes the smallest eigenvalue
   and converges cubically (5–7 steps from the bound), O(m) each;
3. should an iteration not converge (near-multiple extreme eigenvalues make it linear), every
   eigenvalue of T by implicit QL with Wilkinson shifts (``tqli`` of *Numerical Recipes*).

The eigenvalues agree with LAPACK's to a few ε‖A‖ (tests/solver/test_eigen.py); about 2.5 µs
for m = 12 (LAPACK: 13 µs).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .dense import block, vector

__all__ = [
    "eigen_scratch_size",
    "extreme_eigenvalues",
    "extreme_eigenvalues_in",
    "largest_eigenvalue",
    "largest_eigenvalue_in",
    "lowest_eigenvalue",
    "tridiagonal_eigenvalues",
]

EPS = 2.220446049250313e-16
MAX_SWEEPS = 60  # QL iterations per eigenvalue (2–3 are typical); then the best estimate is kept
MAX_LAGUERRE = 40  # Laguerre steps per extreme eigenvalue (5–7 are typical); then QL


@njit(cache=True)
def lowest_eigenvalue(
    d: np.ndarray, e2: np.ndarray, sign: float, x: float, scale: float
) -> tuple[float, bool]:
    """The smallest eigenvalue of the symmetric tridiagonal matrix with diagonal ``sign · d``
    and squared sub-diagonal ``e2[1:]`` (``e2[i]`` couples rows i − 1 and i), by Laguerre's
    iteration from ``x`` ≤ that eigenvalue (a Gershgorin bound); ``scale`` ≥ ‖T‖. Returns the
    eigenvalue and whether the iteration converged (steps below 4 ε · scale, or a pivot no
    longer positive: x is the eigenvalue to rounding)."""
    n = d.shape[0]
    tol = 4.0 * EPS * scale
    for _ in range(MAX_LAGUERRE):
        # pivots p_i of T − xI and their first two derivatives in x
        p = sign * d[0] - x
        if not p > 0.0:
            return x, True
        dp = -1.0
        dpp = 0.0
        inv = 1.0 / p
        g = dp * inv  # p'/p of det(T − xI) = Σ 1/(x − λ_i) < 0
        h = dp * dp * inv * inv  # −(p'/p)' = Σ 1/(x − λ_i)²
        for i in range(1, n):
            t = e2[i] * inv
            p_next = sign * d[i] - x - t
            if not p_next > 0.0:
                return x, True
            dp_next = -1.0 + t * dp * inv
            dpp = t * (dpp * inv - 2.0 * dp * dp * inv * inv)
            p, dp = p_next, dp_next
            inv = 1.0 / p
            g += dp * inv
            h += (dp * dp - dpp * p) * inv * inv
        root = math.sqrt(max((n - 1) * (n * h - g * g), 0.0))
        den = g - root
        if den == 0.0:
            return x, True
        step = -n / den
        x += step
        if step <= tol:
            return x, True
    return x, False


@njit(cache=True)
def tridiagonal_eigenvalues(d: np.ndarray, e: np.ndarray) -> None:
    """The eigenvalues of the symmetric tridiagonal matrix with diagonal ``d`` (n) and
    sub-diagonal ``e[1:]`` (``e[i]`` couples rows i − 1 and i; ``e[0]`` is unused), written
    into ``d`` (unsorted); ``e`` is destroyed. Implicit QL with Wilkinson shifts."""
    n = d.shape[0]
    for i in range(1, n):
        e[i - 1] = e[i]
    if n > 0:
        e[n - 1] = 0.0
    for l in range(n):  # noqa: E741 - the classic name of the active block's top
        sweeps = 0
        while True:
            m = l
            while m < n - 1:
                dd = abs(d[m]) + abs(d[m + 1])
                if abs(e[m]) <= EPS * dd:
                    break
                m += 1
            if m == l or sweeps >= MAX_SWEEPS:
                break
            sweeps += 1
            g = (d[l + 1] - d[l]) / (2.0 * e[l])
            r = math.sqrt(g * g + 1.0)
            g = d[m] - d[l] + e[l] / (g + (r if g >= 0.0 else -r))
            s = 1.0
            c = 1.0
            p = 0.0
            i = m - 1
            underflow = False
            while i >= l:
                f = s * e[i]
                b = c * e[i]
                r = math.sqrt(f * f + g * g)  # no hypot: its libm call costs more than the rest
                e[i + 1] = r
                if r == 0.0:  # recover from underflow: deflate and start again
                    d[i + 1] -= p
                    e[m] = 0.0
                    underflow = True
                    break
                inv = 1.0 / r
                s = f * inv
                c = g * inv
                g = d[i + 1] - p
                r = (d[i] - g) * s + 2.0 * c * b
                p = s * r
                d[i + 1] = g + p
                g = c * r - b
                i -= 1
            if underflow:
                continue
            d[l] -= p
            e[l] = g
            e[m] = 0.0


@njit(cache=True)
def eigen_scratch_size(m: int) -> int:
    """Floats of the scratch of :func:`extreme_eigenvalues_in` for an m × m matrix."""
    return m * m + 5 * m


@njit(cache=True)
def _tridiagonal(A: np.ndarray, work: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal d and sub-diagonal e (``e[i]`` couples rows i − 1 and i, ``e[0]`` = 0) of a
    symmetric tridiagonal matrix similar to ``A`` (m ≥ 1; lower triangle read), by Householder;
    in ``work`` (:func:`eigen_scratch_size`), with room for e² after them (returned third)."""
    m = A.shape[0]
    W = block(work, 0, m, m)
    W[:, :] = A
    d = vector(work, m * m, m)
    e = vector(work, m * m + m, m)
    e[:] = 0.0
    v = vector(work, m * m + 2 * m, m)
    p = vector(work, m * m + 3 * m, m)
    for k in range(m - 2):  # Householder: zero column k below its sub-diagonal
        scale = 0.0
        for i in range(k + 1, m):
            scale += W[i, k] * W[i, k]
        alpha = math.sqrt(scale)
        if alpha == 0.0:
            e[k + 1] = 0.0
            continue
        if W[k + 1, k] > 0.0:
            alpha = -alpha
        vv = 0.0
        for i in range(k + 1, m):
            v[i] = W[i, k]
        v[k + 1] -= alpha
        for i in range(k + 1, m):
            vv += v[i] * v[i]
        e[k + 1] = alpha
        if vv == 0.0:
            continue
        beta = 2.0 / vv
        # p = β A₂₂ v (A₂₂ symmetric: from its lower triangle), then q = p − (β vᵀp / 2) v
        for i in range(k + 1, m):
            s = 0.0
            for j in range(k + 1, i + 1):
                s += W[i, j] * v[j]
            for j in range(i + 1, m):
                s += W[j, i] * v[j]
            p[i] = beta * s
        vp = 0.0
        for i in range(k + 1, m):
            vp += v[i] * p[i]
        half = 0.5 * beta * vp
        for i in range(k + 1, m):
            p[i] -= half * v[i]
        for i in range(k + 1, m):  # A₂₂ −= v qᵀ + q vᵀ (lower triangle)
            vi, qi = v[i], p[i]
            for j in range(k + 1, i + 1):
                W[i, j] -= vi * p[j] + qi * v[j]
    for i in range(m):
        d[i] = W[i, i]
    if m >= 2:
        e[m - 1] = W[m - 1, m - 2]
    return d, e, vector(work, m * m + 4 * m, m)


@njit(cache=True)
def _gershgorin(d: np.ndarray, e: np.ndarray, e2: np.ndarray) -> tuple[float, float]:
    """e² (into ``e2``), and the Gershgorin bounds (lo, hi) of the tridiagonal (d, e)."""
    m = d.shape[0]
    lo = np.inf
    hi = -np.inf
    for i in range(m):
        e2[i] = e[i] * e[i] if i > 0 else 0.0
        radius = (abs(e[i]) if i > 0 else 0.0) + (abs(e[i + 1]) if i + 1 < m else 0.0)
        lo = min(lo, d[i] - radius)
        hi = max(hi, d[i] + radius)
    return lo, hi


@njit(cache=True)
def extreme_eigenvalues(A: np.ndarray, semidefinite: bool = False) -> tuple[float, float]:
    """(smallest, largest) eigenvalue of the symmetric matrix ``A`` (m × m; only its lower
    triangle is read; ``A`` is not changed); (0, 0) for m = 0. ``semidefinite``: A is known
    to be positive semidefinite (a Gram matrix), so the smallest eigenvalue's iteration starts
    at max(Gershgorin bound, 0) — next to a small eigenvalue instead of far left of it (a
    pivot of T − 0·I that is not positive means λ_min ≤ 0 by rounding: 0 is returned)."""
    return extreme_eigenvalues_in(A, semidefinite, np.empty(eigen_scratch_size(A.shape[0])))


@njit(cache=True)
def extreme_eigenvalues_in(
    A: np.ndarray, semidefinite: bool, work: np.ndarray
) -> tuple[float, float]:
    """:func:`extreme_eigenvalues` in the scratch ``work`` (:func:`eigen_scratch_size`)."""
    m = A.shape[0]
    if m == 0:
        return 0.0, 0.0
    d, e, e2 = _tridiagonal(A, work)
    lo, hi = _gershgorin(d, e, e2)
    scale = max(abs(lo), abs(hi))
    start = max(lo, 0.0) if semidefinite else lo
    low, ok_low = lowest_eigenvalue(d, e2, 1.0, start, scale)
    high, ok_high = lowest_eigenvalue(d, e2, -1.0, -hi, scale)
    if ok_low and ok_high:
        return low, -high
    tridiagonal_eigenvalues(d, e)
    lo = d[0]
    hi = d[0]
    for i in range(1, m):
        if d[i] < lo:
            lo = d[i]
        if d[i] > hi:
            hi = d[i]
    return lo, hi


@njit(cache=True)
def largest_eigenvalue(A: np.ndarray) -> float:
    """The largest eigenvalue of the symmetric matrix ``A`` (as :func:`extreme_eigenvalues`,
    without the smallest one: for a Gram matrix known to be singular); 0 for m = 0."""
    return largest_eigenvalue_in(A, np.empty(eigen_scratch_size(A.shape[0])))


@njit(cache=True)
def largest_eigenvalue_in(A: np.ndarray, work: np.ndarray) -> float:
    """:func:`largest_eigenvalue` in the scratch ``work`` (:func:`eigen_scratch_size`)."""
    m = A.shape[0]
    if m == 0:
        return 0.0
    d, e, e2 = _tridiagonal(A, work)
    lo, hi = _gershgorin(d, e, e2)
    high, ok = lowest_eigenvalue(d, e2, -1.0, -hi, max(abs(lo), abs(hi)))
    if ok:
        return -high
    tridiagonal_eigenvalues(d, e)
    top: float = d[0]
    for i in range(1, m):
        top = max(top, d[i])
    return top
