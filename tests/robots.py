"""The robots the suite runs on: every shipped robot and a synthetic one (fixed base, three torso
axes, 6-joint arms; ``tests/model/robot_files.py``), loaded once per session."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

from redundancy.model import RobotDescription, load_robot, shipped_robots
from tests.model.robot_files import synthetic_robot, write_robot

__all__ = ["ALL_ROBOTS", "SYNTHETIC", "robot_named"]

SYNTHETIC = "synthetic"
"""The name that :func:`robot_named` reads as the synthetic robot."""
ALL_ROBOTS = (*shipped_robots(), SYNTHETIC)
"""Every robot the suite knows: the shipped names, then the synthetic robot."""


@functools.cache
def robot_named(name: str) -> RobotDescription:
    """A shipped robot by name, or the synthetic robot for :data:`SYNTHETIC` (written into a
    temporary folder once per session)."""
    if name == SYNTHETIC:
        return load_robot(
            write_robot(Path(tempfile.mkdtemp(prefix="synthetic-")), synthetic_robot())
        )
    return load_robot(name)
