"""The kinematics on every shipped robot and the synthetic fixed-base one: every Jacobian
(control points, swivel angles ψ, redundant coordinates) against central finite differences at
random configurations within the limits (continuous joints within ±π), and the control points
against Pinocchio's forward kinematics of the full URDF."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription

from ..core.test_robots import ROBOTS, _robot
from .test_jacobians import _check


def _random(robot: RobotDescription, rng: np.random.Generator) -> np.ndarray:
    lower, upper, _ = robot.active_limits
    x = robot.home_virtual()
    x[list(robot.active)] = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))
    return x


@pytest.mark.parametrize("name", ROBOTS)
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_jacobians_against_finite_differences(name: str, seed: int) -> None:
    robot = _robot(name)
    _check(_kinematics(name), robot, _random(robot, np.random.default_rng(seed)))


@pytest.mark.parametrize("name", ROBOTS)
def test_control_points_against_the_full_urdf(name: str) -> None:
    """The reduced model's hand frames equal those of Pinocchio's model of the whole URDF with
    every joint the robot file does not move at its ``home`` value."""
    robot = _robot(name)
    kin = _kinematics(name)
    full = pin.buildModelFromUrdf(str(robot.urdf_path))
    data = full.createData()
    rng = np.random.default_rng(7)
    for _ in range(5):
        x = _random(robot, rng)
        kin.update(x)
        q = robot.home_configuration(full)
        for slot in robot.slots:
            for joint, coef in slot.drives:
                if full.existJointName(joint):
                    _set(full, q, joint, coef * x[slot.index])
        pin.framesForwardKinematics(full, data, q)
        base = np.eye(4)
        if robot.added_base:  # x, y, θ added between the odometry frame and the URDF root
            vx, vy, vt = (x[robot.index(n)] for n in robot.base_names)
            base[:2, :2] = [[np.cos(vt), -np.sin(vt)], [np.sin(vt), np.cos(vt)]]
            base[:2, 3] = vx, vy
        for a, arm in enumerate(robot.arms.values()):
            T = base @ data.oMf[full.getFrameId(arm.hand)].homogeneous
            np.testing.assert_allclose(kin.control_point[a], T, atol=1e-9)


def _set(model: pin.Model, q: np.ndarray, joint: str, value: float) -> None:
    j = model.joints[model.getJointId(joint)]
    if j.nq == 2:  # continuous: cos, sin
        q[j.idx_q : j.idx_q + 2] = np.cos(value), np.sin(value)
    else:
        q[j.idx_q] = value


_KINEMATICS: dict[str, Kinematics] = {}


def _kinematics(name: str) -> Kinematics:
    if name not in _KINEMATICS:
        _KINEMATICS[name] = Kinematics(_robot(name))
    return _KINEMATICS[name]
