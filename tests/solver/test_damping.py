"""The damping law and the damped pseudo-inverse on their own (solver/damping.py)."""

from __future__ import annotations

import numpy as np
import pytest

from redundancy.solver import Damping, damped_inverse

DAMPING = Damping(threshold=0.04, max_damping=0.04)


def test_no_damping_at_and_above_the_threshold() -> None:
    assert DAMPING.lambda_sq(0.04) == 0.0
    assert DAMPING.lambda_sq(1.0) == 0.0


def test_damping_is_continuous_and_grows_toward_the_singularity() -> None:
    sigmas = np.linspace(0.0, 0.05, 501)
    lam = np.array([DAMPING.lambda_sq(float(s)) for s in sigmas])
    assert lam[0] == pytest.approx(0.04**2)  # full damping at σ_min = 0
    assert np.all(np.diff(lam) <= 1e-18)  # never grows as σ_min grows
    assert np.max(np.abs(np.diff(lam))) < 0.04**2 * 0.02  # no jump anywhere (step 1e-4)


def test_well_conditioned_is_the_exact_pseudo_inverse() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        J = rng.normal(size=(6, 18))
        inv = damped_inverse(J, DAMPING)
        assert inv.lambda_sq == 0.0
        np.testing.assert_allclose(inv.pinv, np.linalg.pinv(J), atol=1e-10)
        assert inv.condition == pytest.approx(inv.sigma[-1] / inv.sigma[0])


def test_a_singular_jacobian_gives_a_bounded_inverse() -> None:
    rng = np.random.default_rng(4)
    J = rng.normal(size=(6, 18))
    J[5] = J[4] * (1.0 + 1e-12)  # two rows the same: σ_min ≈ 0
    inv = damped_inverse(J, DAMPING)
    assert inv.condition < 1e-9
    assert inv.lambda_sq == pytest.approx(0.04**2, rel=1e-6)
    # σ/(σ² + λ²) ≤ 1/(2λ): the damped inverse never blows up
    assert np.linalg.norm(inv.pinv, 2) <= 1.0 / (2.0 * 0.04) + 1e-9


def test_empty_jacobians() -> None:
    none = damped_inverse(np.zeros((0, 5)), DAMPING)
    assert none.pinv.shape == (5, 0) and none.condition == 1.0
    zero = damped_inverse(np.zeros((3, 5)), DAMPING)
    assert not zero.pinv.any() and zero.condition == 0.0
