"""Every Jacobian (control points, ψ, r) against central finite differences, at random
configurations and near the degenerate cases of ψ."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription

from .conftest import random_virtual

H = 1e-6


def _snapshot(kin: Kinematics, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    kin.update(x)
    return kin.control_point.copy(), kin.swivel.copy(), kin.redundant.copy()


def _fd(kin: Kinematics, robot: RobotDescription, x: np.ndarray):  # type: ignore[no-untyped-def]
    n = robot.n_active
    cp_fd = np.zeros((kin.n_arms, 6, n))
    psi_fd = np.zeros((kin.n_arms, n))
    r_fd = np.zeros((robot.n_redundant, n))
    for k, slot in enumerate(robot.active):
        xp, xm = x.copy(), x.copy()
        xp[slot] += H
        xm[slot] -= H
        Tp, psip, rp = _snapshot(kin, xp)
        Tm, psim, rm = _snapshot(kin, xm)
        for a in range(kin.n_arms):
            cp_fd[a, :3, k] = (Tp[a][:3, 3] - Tm[a][:3, 3]) / (2 * H)
            cp_fd[a, 3:, k] = pin.log3(Tp[a][:3, :3] @ Tm[a][:3, :3].T) / (2 * H)
        psi_fd[:, k] = np.angle(np.exp(1j * (psip - psim))) / (2 * H)
        r_fd[:, k] = (rp - rm) / (2 * H)
    return cp_fd, psi_fd, r_fd


def _check(kin: Kinematics, robot: RobotDescription, x: np.ndarray, psi_tol: float = 1e-5) -> None:
    kin.update(x)
    J = kin.control_point_jacobian.copy()
    Jpsi = kin.swivel_jacobian.copy()
    Jr = kin.redundant_jacobian.copy()
    defined = kin.swivel_defined.copy()
    cp_fd, psi_fd, r_fd = _fd(kin, robot, x)
    np.testing.assert_allclose(J, cp_fd, atol=1e-6)
    for a in range(kin.n_arms):
        if defined[a]:
            scale = max(1.0, float(np.abs(psi_fd[a]).max()))
            np.testing.assert_allclose(Jpsi[a], psi_fd[a], atol=psi_tol * scale)
    rows = [i for i, ax in enumerate(robot.redundant) if ax.arm is None]
    np.testing.assert_allclose(Jr[rows], r_fd[rows], atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_jacobians_random(kin: Kinematics, robot: RobotDescription, seed: int) -> None:
    x = random_virtual(robot, np.random.default_rng(seed))
    _check(kin, robot, x)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), offset_mm=st.floats(-150, 150))
def test_control_point_offset(
    kin: Kinematics, robot: RobotDescription, seed: int, offset_mm: float
) -> None:
    rng = np.random.default_rng(seed)
    x = random_virtual(robot, rng)
    T = pin.SE3(pin.exp3(rng.normal(size=3)), np.array([0.0, 0.3, 1.0]) * offset_mm / 1000)
    for a in range(kin.n_arms):
        kin.set_offset(a, T.homogeneous)
    try:
        _check(kin, robot, x)
        kin.update(x)
        poses = kin.control_point.copy()
        for a in range(kin.n_arms):
            kin.set_offset(a, np.eye(4))
        kin.update(x)
        for a in range(kin.n_arms):
            np.testing.assert_allclose(poses[a], kin.control_point[a] @ T.homogeneous, atol=1e-12)
    finally:
        for a in range(kin.n_arms):
            kin.set_offset(a, np.eye(4))


def test_against_pinocchio_frame_jacobian(kin: Kinematics, robot: RobotDescription) -> None:
    """The control-point Jacobian equals Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian times
    the tangent map (the coupled waist column included)."""
    rng = np.random.default_rng(11)
    M = kin.pin.coordinates.tangent
    for _ in range(10):
        x = random_virtual(robot, rng)
        kin.update(x)
        q = kin.configuration(x)
        data = kin.model.createData()
        pin.computeJointJacobians(kin.model, data, q)
        pin.updateFramePlacements(kin.model, data)
        for a, fid in enumerate(kin.pin.hand_frame):
            Jf = pin.getFrameJacobian(kin.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(kin.control_point_jacobian[a], Jf @ M, atol=1e-12)
            np.testing.assert_allclose(kin.control_point[a], data.oMf[fid].homogeneous, atol=1e-12)
    waist = robot.active_waist[0]
    lower = kin.model.joints[kin.model.getJointId("lumbar_lower_joint")].idx_v
    upper = kin.model.joints[kin.model.getJointId("lumbar_upper_joint")].idx_v
    assert M[lower, waist] == -1 / 3
    assert M[upper, waist] == 4 / 3


def _straight_arm_j4(kin: Kinematics, robot: RobotDescription, arm: int) -> float:
    """The elbow angle J4 at which E lies on the line S–W (bisection on the signed distance)."""
    j4 = robot.arm_slots(kin.arm_names[arm])[3]

    def signed(value: float) -> float:
        x = np.zeros(robot.n_slots)
        x[j4] = value
        kin.update(x)
        S, E, W = kin.points[arm]
        u = (W - S) / np.linalg.norm(W - S)
        b = (E - S) - np.dot(E - S, u) * u
        return float(b[0])  # the elbow offset is forward (x) in this family of poses

    lo, hi = -0.01, 0.5
    assert signed(lo) * signed(hi) < 0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if signed(lo) * signed(mid) <= 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def test_near_straight_arm(kin: Kinematics, robot: RobotDescription) -> None:
    """Near the straight arm ψ stays finite, is flagged when undefined, and its Jacobian is right
    while it is defined."""
    rng = np.random.default_rng(5)
    for arm in range(kin.n_arms):
        j4_straight = _straight_arm_j4(kin, robot, arm)
        assert 0.0 < j4_straight < 0.3
        for dist in (1e-2, 3e-3):
            x = np.zeros(robot.n_slots)
            x[robot.arm_slots(kin.arm_names[arm])[0]] = 0.6  # swing forward: S–W not along g
            x[robot.arm_slots(kin.arm_names[arm])[3]] = j4_straight + dist
            x[list(robot.active)[3]] = rng.uniform(0, 0.3)
            kin.update(x)
            assert kin.swivel_defined[arm]
            _check(kin, robot, x, psi_tol=1e-3)
        x = np.zeros(robot.n_slots)
        x[robot.arm_slots(kin.arm_names[arm])[0]] = 0.6
        x[robot.arm_slots(kin.arm_names[arm])[3]] = j4_straight
        kin.swivel[arm] = 0.123
        kin.update(x)
        assert not kin.swivel_defined[arm]
        assert kin.swivel[arm] == 0.123  # the last defined value is kept
        assert np.all(kin.swivel_jacobian[arm] == 0.0)
        assert np.all(np.isfinite(kin.redundant)) and np.all(np.isfinite(kin.redundant_jacobian))


def test_near_parallel_to_trunk_down(kin: Kinematics, robot: RobotDescription) -> None:
    """Arms hanging (S–W along the trunk's down direction): ψ undefined at q = 0, finite and right
    just off it."""
    kin.update(np.zeros(robot.n_slots))
    assert not kin.swivel_defined.any()
    assert np.all(np.isfinite(kin.swivel))
    for tilt in (0.05, 0.01):
        for arm in range(kin.n_arms):
            x = np.zeros(robot.n_slots)
            slots = robot.arm_slots(kin.arm_names[arm])
            x[slots[1]] = -tilt  # abduct a little: S–W leaves the down direction
            x[slots[3]] = 0.8
            kin.update(x)
            assert kin.swivel_defined[arm]
            _check(kin, robot, x, psi_tol=1e-3)


def _rotate_about_shoulder_wrist(
    kin: Kinematics, robot: RobotDescription, x: np.ndarray, arm: int, phi: float
) -> np.ndarray:
    """Joint values that rotate the arm rigidly by ``phi`` about the S–W line (J4 kept): the
    upper-arm link's orientation becomes Rot(u, φ)·R; solved for J1–J3 by Newton steps."""
    name = kin.arm_names[arm]
    slots = list(robot.arm_slots(name))[:3]
    j3 = kin.model.getJointId(f"{name[0]}_arm_j3_joint")
    kin.update(x)
    S, _, W = kin.points[arm]
    u = (W - S) / np.linalg.norm(W - S)
    q = kin.configuration(x)
    data = kin.model.createData()
    pin.forwardKinematics(kin.model, data, q)
    target = pin.exp3(u * phi) @ data.oMi[j3].rotation
    y = x.copy()
    for _ in range(50):
        q = kin.configuration(y)
        pin.computeJointJacobians(kin.model, data, q)
        R = data.oMi[j3].rotation
        err = pin.log3(target @ R.T)
        if np.linalg.norm(err) < 1e-13:
            break
        Jw = pin.getJointJacobian(kin.model, data, j3, pin.WORLD)[3:]
        cols = [
            kin.model.joints[kin.model.getJointId(f"{name[0]}_arm_j{i}_joint")].idx_v
            for i in (1, 2, 3)
        ]
        y[slots] += np.linalg.solve(Jw[:, cols], err)
    return y


def test_swivel_invariance_and_rotation(kin: Kinematics, robot: RobotDescription) -> None:
    rng = np.random.default_rng(7)
    count = 0
    while count < 20:
        x = random_virtual(robot, rng)
        kin.update(x)
        if not kin.swivel_defined.all() or (kin.swivel_measure[:, 1] < 0.02).any():
            continue
        count += 1
        psi0 = kin.swivel.copy()
        # motions that do not change S, E, W relative to the trunk leave ψ unchanged
        y = x.copy()
        for name in kin.arm_names:
            for j in robot.arm_slots(name)[4:]:
                y[j] += rng.uniform(-0.3, 0.3)
        for v in ("vehicle_x", "vehicle_y", "vehicle_theta"):
            y[robot.index(v)] += rng.uniform(-1, 1)
        kin.update(y)
        np.testing.assert_allclose(kin.swivel, psi0, atol=1e-10)
        # rotating the elbow about the shoulder–wrist line changes ψ by the applied angle
        arm = int(rng.integers(0, kin.n_arms))
        phi = float(rng.uniform(-0.5, 0.5))
        z = _rotate_about_shoulder_wrist(kin, robot, x, arm, phi)
        kin.update(x)
        W0 = kin.points[arm][2].copy()
        kin.update(z)
        np.testing.assert_allclose(kin.points[arm][2], W0, atol=1e-10)
        change = math.remainder(kin.swivel[arm] - psi0[arm], 2 * math.pi)
        assert abs(change - phi) < 1e-9
