"""Small dense linear algebra for the compiled solver (numba): Cholesky factor and solves, Gram
matrices and products in plain loops.

At the solver's sizes (≤ ~30 rows, 18 columns) a BLAS call with its allocation and dispatch
costs more than the arithmetic, and LAPACK's solvers add workspace queries and checks; these
loops run over contiguous rows. The ``*_into`` kernels write into arrays the caller gives (views
of the solver's scratch, :func:`block`/:func:`vector`/:func:`flags`: no allocation, no reference
count); the others allocate their results (for the tests and the IK).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .._views import borrowed

__all__ = [
    "block",
    "cholesky",
    "cholesky_into",
    "cholesky_solve",
    "cholesky_solve_into",
    "factor_into",
    "flags",
    "gram",
    "gram_into",
    "matmul",
    "matmul_into",
    "matvec",
    "matvec_into",
    "nonzero_columns",
    "solve_lower",
    "solve_spd",
    "solve_upper",
    "tail",
    "vector",
]


@njit(cache=True)
def _check(W: np.ndarray, end: int) -> None:
    if end > W.shape[0]:
        raise IndexError("solver scratch too small")


@njit(cache=True)
def block(W: np.ndarray, o: int, m: int, k: int) -> np.ndarray:
    """An m × k view of the scratch ``W`` (1-D, C-contiguous) from float ``o`` on, without a
    reference count (:func:`redundancy._views.borrowed`: only inside the call that owns ``W``);
    bounds checked."""
    _check(W, o + m * k)
    return borrowed(W, o, (m, k))


@njit(cache=True)
def vector(W: np.ndarray, o: int, m: int) -> np.ndarray:
    """A vector of m floats of the scratch ``W`` from ``o`` on (as :func:`block`)."""
    _check(W, o + m)
    return borrowed(W, o, (m,))


@njit(cache=True)
def tail(W: np.ndarray, o: int) -> np.ndarray:
    """The scratch ``W`` from float ``o`` on (as :func:`block`): the room a callee may use."""
    _check(W, o)
    return borrowed(W, o, (W.shape[0] - o,))


@njit(cache=True)
def flags(W: np.ndarray, o: int, m: int) -> np.ndarray:
    """m 64-bit integers (flags or indices) in the floats ``o`` … ``o + m`` of ``W``."""
    _check(W, o + m)
    return borrowed(W.view(np.int64), o, (m,))


@njit(cache=True)
def factor_into(A: np.ndarray, p: int, L: np.ndarray) -> None:
    """The Cholesky factor of A[:p, :p] (symmetric positive definite) into the lower triangle
    of L[:p, :p] (A = L Lᵀ; pivots below 1e-300 clamped)."""
    for j in range(p):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        d = math.sqrt(max(d, 1e-300))
        L[j, j] = d
        for i in range(j + 1, p):
            v = A[i, j]
            for k in range(j):
                v -= L[i, k] * L[j, k]
            L[i, j] = v / d


@njit(cache=True)
def cholesky_into(A: np.ndarray, L: np.ndarray) -> np.ndarray:
    """L (m × m, lower triangular, upper triangle zeroed) with A = L Lᵀ for a symmetric
    positive-definite A; returns ``L``."""
    m = A.shape[0]
    for i in range(m):
        for j in range(i + 1, m):
            L[i, j] = 0.0
    factor_into(A, m, L)
    return L


@njit(cache=True)
def cholesky(A: np.ndarray) -> np.ndarray:
    """L (lower triangular) with A = L Lᵀ for a symmetric positive-definite A (m × m)."""
    m = A.shape[0]
    return cholesky_into(A, np.empty((m, m)))


@njit(cache=True)
def solve_lower(L: np.ndarray, X: np.ndarray) -> None:
    """X ← L⁻¹ X in place (L lower triangular m × m, X m × r). Row operations over the r
    right-hand sides at once: per entry the same operations in the same order as one column
    at a time (the same rounding), in contiguous rows."""
    m = L.shape[0]
    r = X.shape[1]
    for i in range(m):
        for k in range(i):
            f = L[i, k]
            for c in range(r):
                X[i, c] -= f * X[k, c]
        d = L[i, i]
        for c in range(r):
            X[i, c] /= d


@njit(cache=True)
def solve_upper(L: np.ndarray, X: np.ndarray) -> None:
    """X ← L⁻ᵀ X in place (as :func:`solve_lower`)."""
    m = L.shape[0]
    r = X.shape[1]
    for i in range(m - 1, -1, -1):
        for k in range(i + 1, m):
            f = L[k, i]
            for c in range(r):
                X[i, c] -= f * X[k, c]
        d = L[i, i]
        for c in range(r):
            X[i, c] /= d


@njit(cache=True)
def cholesky_solve(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """X with A X = B for a symmetric positive-definite A (m × m; B m × r), by Cholesky."""
    L = cholesky(A)
    X = B.copy()
    solve_lower(L, X)
    solve_upper(L, X)
    return X


@njit(cache=True)
def cholesky_solve_into(A: np.ndarray, X: np.ndarray, L: np.ndarray) -> np.ndarray:
    """X ← A⁻¹ X in place (:func:`cholesky_solve`, the factor into ``L``, m × m); returns X."""
    cholesky_into(A, L)
    solve_lower(L, X)
    solve_upper(L, X)
    return X


@njit(cache=True)
def nonzero_columns(J: np.ndarray) -> int:
    """The number of columns of ``J`` with a nonzero entry (an upper bound of its rank)."""
    m, k = J.shape
    count = 0
    for c in range(k):
        for i in range(m):
            if J[i, c] != 0.0:
                count += 1
                break
    return count


@njit(cache=True)
def gram(J: np.ndarray) -> np.ndarray:
    """J Jᵀ (m × m), in loops: a BLAS call costs more at these sizes. Each entry summed over
    the columns in order, the innermost loop over independent entries (a row of the lower
    triangle, from a contiguous Jᵀ), not along one entry's chain of dependent additions."""
    m, k = J.shape
    return gram_into(J, np.empty((m, m)), np.empty((k, m)))


@njit(cache=True)
def gram_into(J: np.ndarray, A: np.ndarray, JT: np.ndarray) -> np.ndarray:
    """:func:`gram` into ``A`` (m × m), with ``JT`` (k × m) for Jᵀ; returns ``A``."""
    m, k = J.shape
    for c in range(k):
        for i in range(m):
            JT[c, i] = J[i, c]
    A[:, :] = 0.0
    for i in range(m):
        for c in range(k):
            f = J[i, c]
            for j in range(i + 1):
                A[i, j] += f * JT[c, j]
    for i in range(m):
        for j in range(i):
            A[j, i] = A[i, j]
    return A


@njit(cache=True)
def solve_spd(A: np.ndarray, b: np.ndarray, p: int, L: np.ndarray, x: np.ndarray) -> None:
    """x[:p] with A[:p, :p] x = b[:p] (symmetric positive definite), by Cholesky into
    L[:p, :p]: the operations of :func:`cholesky_solve` for one right-hand side, without an
    allocation."""
    factor_into(A, p, L)
    for i in range(p):
        v = b[i]
        for k in range(i):
            v -= L[i, k] * x[k]
        x[i] = v / L[i, i]
    for i in range(p - 1, -1, -1):
        v = x[i]
        for k in range(i + 1, p):
            v -= L[k, i] * x[k]
        x[i] = v / L[i, i]


@njit(cache=True)
def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B (m × r, r × c) in loops over contiguous rows: at these sizes (≤ 18 × 18) a BLAS
    call with its allocation costs more than the products."""
    return matmul_into(A, B, np.empty((A.shape[0], B.shape[1])))


@njit(cache=True)
def matmul_into(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> np.ndarray:
    """:func:`matmul` into ``out`` (m × c, not ``A`` nor ``B``); returns ``out``."""
    m, r = A.shape
    c = B.shape[1]
    out[:, :] = 0.0
    for i in range(m):
        for k in range(r):
            f = A[i, k]
            for j in range(c):
                out[i, j] += f * B[k, j]
    return out


@njit(cache=True)
def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x (m × r, r), in loops (each entry summed in order; the innermost loop over the
    independent entries)."""
    return matvec_into(A, x, np.empty(A.shape[0]))


@njit(cache=True)
def matvec_into(A: np.ndarray, x: np.ndarray, out: np.ndarray) -> np.ndarray:
    """:func:`matvec` into ``out`` (m, not ``x``); returns ``out``."""
    m, r = A.shape
    out[:] = 0.0
    for k in range(r):
        f = x[k]
        for i in range(m):
            out[i] += A[i, k] * f
    return out
