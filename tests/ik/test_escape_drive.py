"""The escape's way of moving a differential base toward q* (turn, drive, turn;
redundancy.core.escape.drive_goal), in both implementations of the attraction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from redundancy.core.escape import (
    DRIVE_TURN,
    attraction_step,
    attraction_step_reference,
    drive_goal,
)


def test_far_goal_sideways_turns_first_and_does_not_drive() -> None:
    # the goal 0.3 m to the left of a base facing +x: turn to +y (π/2) before driving
    forward, heading = drive_goal(0.0, 0.0, 0.0, 0.0, 0.3, 0.0)
    assert forward == 0.0 and heading == pytest.approx(math.pi / 2)
    # behind: drive backward (no half turn)
    forward, heading = drive_goal(0.0, 0.0, 0.0, -0.3, 0.0, 0.5)
    assert forward == pytest.approx(-0.3) and heading == pytest.approx(0.0, abs=1e-12)
    # aligned: drive the whole distance
    forward, heading = drive_goal(0.0, 0.0, 0.3, 0.2 * math.cos(0.3), 0.2 * math.sin(0.3), 1.0)
    assert forward == pytest.approx(0.2) and heading == pytest.approx(0.3)


def test_near_goal_turns_to_its_heading_and_the_blend_is_continuous() -> None:
    forward, heading = drive_goal(0.0, 0.0, 0.0, 0.5 * DRIVE_TURN, 0.0, 1.0)
    assert heading == pytest.approx(1.0)
    assert forward == 0.0  # 57° still to turn: not yet
    forward, _ = drive_goal(0.0, 0.0, 1.0, 0.5 * DRIVE_TURN, 0.0, 1.0)
    assert forward == pytest.approx(0.5 * DRIVE_TURN * math.cos(1.0))  # the projection
    # across the blend (DRIVE_TURN … 2 DRIVE_TURN) the heading changes continuously
    dists = np.linspace(0.5 * DRIVE_TURN, 3 * DRIVE_TURN, 2001)
    headings = np.array([drive_goal(0.0, 0.0, 0.2, d, 0.0, 1.0)[1] for d in dists])
    assert np.max(np.abs(np.diff(headings))) < 1e-2


def test_heading_within_pi_of_the_current_one() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        x, y, gx, gy = rng.uniform(-1, 1, 4)
        theta, gtheta = rng.uniform(-10, 10, 2)
        _, heading = drive_goal(x, y, theta, gx, gy, gtheta)
        assert abs(heading - theta) <= math.pi + 1e-12


def test_compiled_attraction_equals_the_reference_on_a_differential_base() -> None:
    rng = np.random.default_rng(7)
    n = 8
    for _ in range(200):
        x = rng.uniform(-1, 1, n)
        goal = x + rng.uniform(-0.5, 0.5, n)
        free = rng.uniform(size=n) < 0.8
        free[0] = free[2] = True
        free[1] = False  # the solver's differential columns: no sideways coordinate
        step = rng.uniform(0.001, 0.02, n)
        ref = attraction_step_reference(x, free, goal, step, 0.05, (0, 1, 2))
        out = np.zeros(n)
        attraction_step(x, free.astype(np.int64), goal, step, 0.05, True, 0, 1, 2, out)
        np.testing.assert_allclose(out, ref, atol=1e-15, rtol=1e-13)
        assert np.all(np.abs(ref) <= step * (1 + 1e-12))  # at most the velocity limits
        assert ref[1] == 0.0
