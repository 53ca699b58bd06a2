"""Suite-wide settings and shared fixtures.

Fixtures: ``robot`` (the bundled SmartPal5), ``kin`` (its kinematics) and ``synthetic`` (the
synthetic robot of ``tests/model/robot_files.py``), each built once per session; a directory's
own fixture of the same name takes precedence. Helpers for any test: ``tests/robots.py`` (every
robot by name), ``tests/waiting.py`` (bounded waits).

Hypothesis: no deadline on any example. A deadline is a wall-clock assertion (200 ms by
default): on a loaded machine an example once took 276 ms and failed a correct test
(``tests/kinematics/test_omni_drive.py``); what a property test asserts must hold under any
load. Speed lives in ``make bench``.
"""

from __future__ import annotations

import pytest
from hypothesis import settings

from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription, load_robot
from tests.robots import SYNTHETIC, robot_named

settings.register_profile("any-load", deadline=None)
settings.load_profile("any-load")


@pytest.fixture(scope="session")
def robot() -> RobotDescription:
    """The bundled robot (SmartPal5)."""
    return load_robot()


@pytest.fixture(scope="session")
def kin(robot: RobotDescription) -> Kinematics:
    """The kinematics of :func:`robot`."""
    return Kinematics(robot)


@pytest.fixture(scope="session")
def synthetic() -> RobotDescription:
    """The synthetic robot (fixed base, three torso axes, 6-joint arms)."""
    return robot_named(SYNTHETIC)
