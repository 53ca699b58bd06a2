"""The compiled step (solver/compiled.py) against the reference (solver/step.py) on random
problems: the two implementations are kept in lockstep."""

from __future__ import annotations

import numpy as np
import pytest

from redundancy.solver import Damping, StepProblem, StepResult, solve_step
from redundancy.solver.compiled import solve_step_compiled

from .test_step import DAMPING, N, problem


def compiled(p: StepProblem, damping: Damping, max_iterations: int = 8) -> StepResult:
    """:func:`solve_step_compiled` called with ``p`` (no swivel limits)."""
    n = p.x.shape[0]
    dx = np.zeros(n)
    cJ = p.collision_J if p.collision_J is not None else np.zeros((0, n))
    cb = p.collision_b if p.collision_b is not None else np.zeros(0)
    ix, iy, planar = p.planar if p.planar is not None else (-1, -1, 0.0)
    preferred = p.preferred if p.preferred is not None else np.zeros(n)
    condition, iterations, scale, active = solve_step_compiled(
        p.x, p.free, p.lower, p.upper, p.max_step,
        p.strict_J, p.strict_e, p.strict_J.shape[0], p.task_J, p.task_e, p.task_J.shape[0],
        p.weights, ix, iy, planar,
        np.zeros((0, n)), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0, dtype=bool),
        damping.threshold, damping.max_damping, max_iterations, dx, preferred,
        np.ascontiguousarray(cJ), cb, cJ.shape[0],
    )  # fmt: skip
    return StepResult(dx, condition, iterations, np.zeros(n, dtype=bool), scale, active)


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
        ref = solve_step(p, DAMPING)
        fast = compiled(p, DAMPING)
        np.testing.assert_allclose(fast.dx, ref.dx, atol=1e-9)
        assert fast.iterations == ref.iterations
        assert fast.collision_active == ref.collision_active
        assert fast.scale == pytest.approx(ref.scale, abs=1e-12)
