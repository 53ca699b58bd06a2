from __future__ import annotations

import numpy as np

from redundancy.model import RobotDescription


def random_virtual(robot: RobotDescription, rng: np.random.Generator) -> np.ndarray:
    """A random virtual-model vector (SI) within the active limits; vehicle within ±2 m, ±π."""
    lower, upper, _ = robot.active_limits
    lower = np.maximum(lower, [-2.0, -2.0, -np.pi] + [-np.inf] * (len(lower) - 3))
    upper = np.minimum(upper, [2.0, 2.0, np.pi] + [np.inf] * (len(upper) - 3))
    x = np.zeros(robot.n_slots)
    x[list(robot.active)] = rng.uniform(lower, upper)
    return x
