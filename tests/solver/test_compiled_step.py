"""The compiled step (solver/compiled.py) against the reference (solver/step.py) on random
problems: the two implementations are kept in lockstep."""

from __future__ import annotations

import numpy as np
import pytest

from redundancy.solver import Damping, StepProblem, StepResult, solve_step
from redundancy.solver.compiled import (
    LEVEL0_ROOM,
    _damped_gram,
    solve_step_compiled,
    solver_scratch_size,
)
from redundancy.solver.damping import damped_inverse

from .test_step import DAMPING, N, problem


def compiled(p: StepProblem, damping: Damping, max_iterations: int = 8) -> StepResult:
    """:func:`solve_step_compiled` called with ``p`` (no swivel limits)."""
    n = p.x.shape[0]
    dx = np.zeros(n)
    cJ = p.collision_J if p.collision_J is not None else np.zeros((0, n))
    cb = p.collision_b if p.collision_b is not None else np.zeros(0)
    ix, iy, planar = p.planar if p.planar is not None else (-1, -1, 0.0)
    preferred = p.preferred if p.preferred is not None else np.zeros(n)
    m1, m2 = p.strict_J.shape[0], p.task_J.shape[0]
    scratch = np.full(solver_scratch_size(n, m1, m2, cJ.shape[0], 0), np.nan)
    condition, iterations, scale, active = solve_step_compiled(
        p.x, p.free, p.lower, p.upper, p.max_step,
        p.strict_J, p.strict_e, p.strict_J.shape[0], p.task_J, p.task_e, p.task_J.shape[0],
        p.weights, ix, iy, planar,
        np.zeros((0, n)), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool),
        damping.threshold, damping.max_damping, max_iterations, dx, preferred,
        np.ascontiguousarray(cJ), cb, cJ.shape[0], scratch,
    )  # fmt: skip
    return StepResult(dx, condition, iterations, np.zeros(n, dtype=bool), scale, active)


def _agree(p: StepProblem) -> tuple[StepResult, StepResult]:
    """The reference and compiled steps of ``p``, checked to give the same step, iterations
    and active collision rows."""
    ref = solve_step(p, DAMPING)
    fast = compiled(p, DAMPING)
    np.testing.assert_allclose(fast.dx, ref.dx, atol=1e-9)
    assert fast.iterations == ref.iterations
    assert fast.collision_active == ref.collision_active
    return ref, fast


@pytest.mark.parametrize("roomy", [True, False])
def test_compiled_and_reference_agree(roomy: bool) -> None:
    rng = np.random.default_rng(20 + roomy)
    for _ in range(100):
        cJ = rng.normal(size=(2, N))
        cb = rng.uniform(-0.005, 0.002, 2)
        p = problem(rng, roomy=roomy, collision_J=cJ, collision_b=cb)
        p.free = rng.random(N) > 0.1
        p.preferred = rng.normal(size=N) * 1e-3
        if not roomy:
            p.task_e = p.task_e * 20.0
        ref, fast = _agree(p)
        assert fast.scale == pytest.approx(ref.scale, abs=1e-12)


@pytest.mark.parametrize("strict", [0, 6])
def test_agree_on_a_level_0_of_more_rows_than_nonzero_columns(strict: int) -> None:
    """Many collision rows on a few shared columns (pairs on two arms: the vehicle's and the
    shared joints' columns are 0): level 0's Gram matrix is singular (σ_min = 0 exactly,
    no eigenvalue computed for it), level 0b, the lower levels and the repair (with and
    without level 1) in the rank-m formulas; the reference by its SVDs and 18 × 18 products."""
    rng = np.random.default_rng(40 + strict)
    used = 0
    for trial in range(60):
        mc = 12
        cJ = np.zeros((mc, N))
        cols = rng.choice(N, size=10, replace=False)
        base = rng.normal(size=(4, 10))
        cJ[:, cols] = rng.normal(size=(mc, 4)) @ base + 0.05 * rng.normal(size=(mc, 10))
        cJ[:, cols[:2]] = 0.0  # eight nonzero columns, twelve rows
        cb = rng.uniform(-0.004, 0.001 if trial % 2 else -0.001, mc)
        p = problem(rng, m1=strict, m2=12, collision_J=cJ, collision_b=cb)
        p.task_e = p.task_e * 10.0
        ref, _ = _agree(p)
        used += ref.collision_active >= 9  # more level-0 rows than nonzero columns
    assert used >= 10


def test_a_stack_with_fewer_nonzero_columns_than_rows_has_sigma_min_zero() -> None:
    rng = np.random.default_rng(5)
    J = np.zeros((6, N))
    J[:, :5] = rng.normal(size=(6, 5))
    inv = damped_inverse(J, DAMPING)
    assert inv.condition == 0.0
    assert inv.lambda_sq == DAMPING.max_damping**2
    A, condition, sigma_max, zero = _damped_gram(J, DAMPING.threshold, DAMPING.max_damping)
    assert condition == 0.0 and not zero
    assert sigma_max == pytest.approx(float(inv.sigma[0]), rel=1e-12)
    np.testing.assert_allclose(A, J @ J.T + DAMPING.max_damping**2 * np.eye(6), atol=1e-15)
    A, condition, sigma_max, zero = _damped_gram(J, DAMPING.threshold, DAMPING.max_damping, False)
    assert (condition, sigma_max, zero) == (0.0, 0.0, False)
    np.testing.assert_allclose(A, J @ J.T + DAMPING.max_damping**2 * np.eye(6), atol=1e-15)


def test_more_level_0_rows_than_the_scratch_has_room_for() -> None:
    """Every one of 40 collision rows joins level 0 (b > 0: Δx = 0 violates them), more than
    the scratch's room (LEVEL0_ROOM · n = 36): the step takes its level-0 scratch from the
    heap and agrees with the reference."""
    rng = np.random.default_rng(7)
    mc = 40
    assert mc > LEVEL0_ROOM * N
    used = 0
    for _ in range(10):
        cJ = rng.normal(size=(mc, N))
        cb = rng.uniform(0.0005, 0.002, mc)
        p = problem(rng, collision_J=cJ, collision_b=cb)
        ref = solve_step(p, DAMPING)
        fast = compiled(p, DAMPING)
        np.testing.assert_allclose(fast.dx, ref.dx, atol=1e-9)
        assert fast.collision_active == ref.collision_active
        used += fast.collision_active > LEVEL0_ROOM * N
    assert used >= 5
