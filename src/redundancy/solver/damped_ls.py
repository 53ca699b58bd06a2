"""Damped least squares for the compiled solver (:mod:`.compiled`, numba): the damped Gram
matrix J Jᵀ + λ²I with λ² from σ_min (:mod:`.damping`), the damped pseudo-inverse and solve
through its Cholesky factor, and one level solved in the null space of the ones above.

The ``*_in`` kernels take every temporary from a scratch the caller gives
(:func:`damped_scratch_size` floats, views by :func:`.dense.block`: no allocation, no
reference count); :func:`_damped_gram` allocates it (tests).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .dense import (
    block,
    cholesky_solve_into,
    gram_into,
    matmul_into,
    matvec_into,
    nonzero_columns,
    solve_spd,
    tail,
    vector,
)
from .eigen import extreme_eigenvalues_in, largest_eigenvalue_in

__all__ = [
    "damped_pinv_in",
    "damped_scratch_size",
    "damped_solve_in",
]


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
def damped_pinv_in(
    J: np.ndarray, threshold: float, max_damping: float, P: np.ndarray, work: np.ndarray
) -> tuple[float, float]:
    """The damped pseudo-inverse (k × m) of ``J`` (m × k) into ``P``, in the scratch ``work``
    (:func:`damped_scratch_size`). Returns σ_min/σ_max and σ_max (see :mod:`.damping`).

    J^# = Jᵀ (J Jᵀ + λ² I)⁻¹ with σᵢ² the eigenvalues of J Jᵀ: the same matrix as
    V diag(σ/(σ² + λ²)) Uᵀ from an SVD (λ² = 0 only when σ_min ≥ ε > 0, i.e. J has full row
    rank, so the Gram matrix is positive definite), at a fraction of an SVD's cost."""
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
def damped_solve_in(
    J: np.ndarray,
    e: np.ndarray,
    threshold: float,
    max_damping: float,
    y: np.ndarray,
    work: np.ndarray,
) -> tuple[float, float]:
    """J^# e (the damped least-squares step, without forming J^#; see :func:`damped_pinv_in`)
    into ``y`` (k), in the scratch ``work`` (:func:`damped_scratch_size`). Returns σ_min/σ_max
    and σ_max."""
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
