"""One solver step on its own (solver/step.py): priorities, limits and inequality rows on random
problems, checked against closed forms and the bounds every step must keep."""

from __future__ import annotations

import numpy as np
import pytest

from redundancy.solver import Damping, StepProblem, solve_step

N = 18
DAMPING = Damping()


def problem(
    rng: np.random.Generator, m1: int = 6, m2: int = 6, *, roomy: bool = True, **extra: object
) -> StepProblem:
    """A random step problem over ``N`` coordinates: ``m1`` strict rows, ``m2`` task rows;
    ``roomy``: limits and velocity bounds far from the step (nothing binds)."""
    x = rng.uniform(-1.0, 1.0, N)
    width = 100.0 if roomy else 0.02
    return StepProblem(
        x=x,
        free=np.ones(N, dtype=bool),
        lower=x - rng.uniform(0.5, 1.0, N) * width,
        upper=x + rng.uniform(0.5, 1.0, N) * width,
        max_step=np.full(N, 100.0 if roomy else 0.01),
        strict_J=rng.normal(size=(m1, N)),
        strict_e=rng.normal(size=m1) * 0.01,
        task_J=rng.normal(size=(m2, N)),
        task_e=rng.normal(size=m2) * 0.01,
        weights=rng.uniform(0.5, 2.0, N),
        **extra,  # type: ignore[arg-type]
    )


def prioritised(p: StepProblem) -> np.ndarray:
    """The two-level weighted minimum-norm step by the textbook formula (undamped)."""
    w = 1.0 / np.sqrt(p.weights)
    J1, J2 = p.strict_J * w, p.task_J * w
    P1 = np.linalg.pinv(J1)
    y1 = P1 @ p.strict_e
    N1 = np.eye(N) - P1 @ J1
    y = y1 + N1 @ np.linalg.pinv(J2 @ N1) @ (p.task_e - J2 @ y1)
    dx: np.ndarray = w * y
    return dx


def test_without_limits_it_is_the_prioritised_minimum_norm_step() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        p = problem(rng)
        result = solve_step(p, DAMPING)
        np.testing.assert_allclose(result.dx, prioritised(p), atol=1e-10)
        np.testing.assert_allclose(p.strict_J @ result.dx, p.strict_e, atol=1e-10)
        np.testing.assert_allclose(p.task_J @ result.dx, p.task_e, atol=1e-10)
        assert result.scale == 1.0 and not result.locked.any()


def test_a_conflicting_task_never_disturbs_the_strict_rows() -> None:
    rng = np.random.default_rng(2)
    for _ in range(50):
        p = problem(rng, m1=6, m2=14)  # 20 rows > 18 coordinates: the tasks cannot all hold
        result = solve_step(p, DAMPING)
        np.testing.assert_allclose(p.strict_J @ result.dx, p.strict_e, atol=1e-9)
        assert np.linalg.norm(p.task_J @ result.dx - p.task_e) > 1e-6  # traded, as it must be


def test_every_step_keeps_position_and_velocity_bounds_and_frozen_axes() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        p = problem(rng, roomy=False)
        p.task_e = p.task_e * 50.0  # steps far beyond the bounds
        frozen = rng.random(N) < 0.2
        p.free = ~frozen
        result = solve_step(p, DAMPING)
        assert np.all(np.isfinite(result.dx))
        assert np.all(p.x + result.dx >= p.lower - 1e-12)
        assert np.all(p.x + result.dx <= p.upper + 1e-12)
        assert np.all(np.abs(result.dx) <= p.max_step + 1e-12)
        assert np.all(result.dx[frozen] == 0.0)  # bit-exact, not small


def test_outside_its_range_a_coordinate_moves_back_at_most_at_its_velocity_limit() -> None:
    rng = np.random.default_rng(6)
    p = problem(rng, roomy=False)
    p.upper = p.x.copy()
    p.upper[0] = p.x[0] - 0.5  # coordinate 0 is 0.5 beyond its upper limit
    p.lower = np.minimum(p.lower, p.upper - 1.0)
    result = solve_step(p, DAMPING)
    assert -p.max_step[0] - 1e-12 <= result.dx[0] <= 0.0  # inward, never further out


@pytest.mark.parametrize("seed", range(5))
def test_inequality_rows_hold_after_the_step(seed: int) -> None:
    rng = np.random.default_rng(10 + seed)
    for _ in range(40):
        cJ = rng.normal(size=(3, N))
        cb = rng.uniform(-0.005, 0.005, 3)  # some rows demand a positive rate (push out)
        p = problem(rng, m1=0, m2=6, collision_J=cJ, collision_b=cb)
        free = solve_step(problem_without(p), DAMPING).dx
        result = solve_step(p, DAMPING)
        # what the step must keep: J Δx ≥ b, or ≥ min(b, 0) where it had to be scaled
        assert np.all(cJ @ result.dx >= np.minimum(cb, 0.0) - 1e-9)
        if np.all(cJ @ free >= cb):  # nothing bound: the free step is untouched
            np.testing.assert_allclose(result.dx, free, atol=1e-12)
            assert result.collision_active == 0


def problem_without(p: StepProblem) -> StepProblem:
    """``p`` without its inequality rows."""
    return StepProblem(
        x=p.x, free=p.free, lower=p.lower, upper=p.upper, max_step=p.max_step,
        strict_J=p.strict_J, strict_e=p.strict_e, task_J=p.task_J, task_e=p.task_e,
        weights=p.weights,
    )  # fmt: skip
