"""The compiled extreme eigenvalues (solver/eigen.py) against LAPACK's (``np.linalg.eigvalsh``)."""

from __future__ import annotations

import numpy as np
import pytest

from redundancy.solver.eigen import extreme_eigenvalues, largest_eigenvalue, lowest_eigenvalue


@pytest.mark.parametrize("seed", range(4))
def test_gram_matrices_of_every_shape_agree_with_lapack(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for trial in range(300):
        m, k = (int(v) for v in rng.integers(1, 30, size=2))
        J = rng.standard_normal((m, k)) * 10.0 ** rng.uniform(-3, 1)
        if trial % 3 == 0 and m > 1:
            J[0] = J[1]  # rank-deficient: a zero eigenvalue
        if trial % 5 == 0 and m > 2:
            J[2] = J[1] * (1 + 1e-9)  # two nearly equal rows: a near-zero eigenvalue
        if trial % 11 == 0:  # two equal blocks: every eigenvalue double (Laguerre → QL)
            J = np.kron(np.eye(2), rng.standard_normal((max(m // 2, 1), k)))
        A = J @ J.T
        w = np.linalg.eigvalsh(A)
        low, high = extreme_eigenvalues(A)
        scale = max(float(np.abs(w).max()), 1e-300)
        assert abs(low - w[0]) <= 1e-13 * scale, (m, k, low, w[0])
        assert abs(high - w[-1]) <= 1e-13 * scale, (m, k, high, w[-1])


def test_special_matrices() -> None:
    assert extreme_eigenvalues(np.zeros((0, 0))) == (0.0, 0.0)
    assert extreme_eigenvalues(np.array([[2.5]])) == (2.5, 2.5)
    assert extreme_eigenvalues(np.zeros((5, 5))) == (0.0, 0.0)
    low, high = extreme_eigenvalues(np.diag([3.0, -1.0, 7.0, 0.5]))
    assert (low, high) == (-1.0, 7.0)
    A = np.array([[2.0, 1.0], [1.0, 2.0]])
    assert extreme_eigenvalues(A) == pytest.approx((1.0, 3.0), abs=1e-15)
    B = np.ones((6, 6))  # rank one: 0 (five times) and 6
    low, high = extreme_eigenvalues(B)
    assert abs(low) < 1e-14 and high == pytest.approx(6.0, abs=1e-14)


def test_laguerre_from_the_gershgorin_bound_reaches_the_extremes() -> None:
    rng = np.random.default_rng(11)
    n = 12
    d = rng.standard_normal(n)
    e = rng.standard_normal(n)
    e[0] = 0.0
    T = np.diag(d) + np.diag(e[1:], -1) + np.diag(e[1:], 1)
    w = np.linalg.eigvalsh(T)
    radius = np.abs(e) + np.abs(np.r_[e[1:], 0.0])
    lo, hi = float(np.min(d - radius)), float(np.max(d + radius))
    scale = max(abs(lo), abs(hi))
    low, ok_low = lowest_eigenvalue(d, e * e, 1.0, lo, scale)
    high, ok_high = lowest_eigenvalue(d, e * e, -1.0, -hi, scale)
    assert ok_low and ok_high
    assert low == pytest.approx(w[0], abs=1e-13 * scale)
    assert -high == pytest.approx(w[-1], abs=1e-13 * scale)


def test_the_input_is_left_unchanged() -> None:
    rng = np.random.default_rng(7)
    J = rng.standard_normal((9, 12))
    A = J @ J.T
    before = A.copy()
    extreme_eigenvalues(A)
    np.testing.assert_array_equal(A, before)


def test_gram_matrices_from_zero_and_the_largest_alone_agree_with_lapack() -> None:
    """``semidefinite``: Laguerre from max(Gershgorin bound, 0); :func:`largest_eigenvalue`:
    the top one without the bottom one (collision rows: more rows than nonzero columns)."""
    rng = np.random.default_rng(7)
    for trial in range(600):
        m, k = (int(v) for v in rng.integers(1, 20, size=2))
        J = rng.standard_normal((m, k)) * 10.0 ** rng.uniform(-3, 1)
        if trial % 3 == 0 and m > 1:
            J[0] = J[1]
        if trial % 4 == 0 and m > 2:  # two tiny, close eigenvalues next to 0
            J[2] = J[1] * (1 + 1e-6)
        A = J @ J.T
        w = np.linalg.eigvalsh(A)
        scale = max(float(np.abs(w).max()), 1e-300)
        low, high = extreme_eigenvalues(A, True)
        assert abs(low - w[0]) <= 1e-13 * scale, (m, k, low, w[0])
        assert abs(high - w[-1]) <= 1e-13 * scale, (m, k, high, w[-1])
        assert abs(largest_eigenvalue(A) - w[-1]) <= 1e-13 * scale
    assert largest_eigenvalue(np.zeros((0, 0))) == 0.0
    assert largest_eigenvalue(np.ones((6, 6))) == pytest.approx(6.0, abs=1e-14)
