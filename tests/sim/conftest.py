"""Shared fixtures of the simulator tests.

Each test module starts with ``pytest.importorskip("mujoco")``, so the whole folder is reported
as skipped (not failed) where MuJoCo is not installed; nothing here imports it.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco

if TYPE_CHECKING:
    from redundancy.sim import Simulator


@pytest.fixture
def high_gain() -> Simulator:
    from redundancy.sim import Simulator

    return Simulator(timestep=0.001, mode="high_gain")


@pytest.fixture
def dynamic() -> Simulator:
    from redundancy.sim import Simulator

    return Simulator(timestep=0.001, mode="dynamic")
