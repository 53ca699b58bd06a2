"""The small dense kernels of the compiled solver (solver/dense.py) against NumPy."""

from __future__ import annotations

import numpy as np

from redundancy.solver.dense import (
    cholesky,
    cholesky_solve,
    gram,
    matmul,
    matvec,
    nonzero_columns,
    solve_lower,
    solve_spd,
)


def test_products_and_gram_agree_with_numpy() -> None:
    rng = np.random.default_rng(3)
    for m, r, c in [(1, 1, 1), (12, 18, 18), (15, 18, 12), (3, 7, 5)]:
        A = rng.standard_normal((m, r))
        B = rng.standard_normal((r, c))
        x = rng.standard_normal(r)
        np.testing.assert_allclose(matmul(A, B), A @ B, atol=1e-13)
        np.testing.assert_allclose(matvec(A, x), A @ x, atol=1e-13)
        np.testing.assert_allclose(gram(A), A @ A.T, atol=1e-13)


def test_cholesky_solves_agree_with_numpy() -> None:
    rng = np.random.default_rng(4)
    for m in (1, 6, 15):
        J = rng.standard_normal((m, 18))
        A = J @ J.T + 1e-3 * np.eye(m)
        B = rng.standard_normal((m, 4))
        L = cholesky(A)
        np.testing.assert_allclose(L @ L.T, A, atol=1e-12)
        np.testing.assert_allclose(cholesky_solve(A, B), np.linalg.solve(A, B), atol=1e-9)
        K = B.copy()
        solve_lower(L, K)
        np.testing.assert_allclose(L @ K, B, atol=1e-12)
        # one right-hand side in preallocated buffers, on a leading block: the same numbers
        p = max(m - 2, 1)
        x = np.full(m, np.nan)
        solve_spd(A, B[:, 0], p, np.empty((m, m)), x)
        expected = cholesky_solve(A[:p, :p].copy(), B[:p, :1].copy())[:, 0]
        assert np.array_equal(x[:p], expected)


def test_nonzero_columns() -> None:
    J = np.zeros((3, 6))
    assert nonzero_columns(J) == 0
    J[1, 2] = 1e-30
    J[0, 5] = -2.0
    J[2, 5] = 1.0
    assert nonzero_columns(J) == 2
