"""Issue 13: the streamlined per-cycle code gives the numbers of the plain NumPy code it
replaced, bit for bit (the plain versions are kept here as the reference), and the trajectory's
kept references are those a fresh sample gives."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from redundancy.components.quintic import Quintic
from redundancy.components.trajectory_so3 import _SERIES_BELOW, _a, _series, exp_so3, hat
from redundancy.kinematics.omni_drive import OmniDrive, _pose
from redundancy.model import load_robot
from redundancy.model.ports import from_si, poses_to_port

from .test_trajectory import LAYOUTS, LEFT0, feed, hand_target, hands, out, rot, started, transform

RNG_SEED = 13


# ------------------------------------------------------------------ the plain references
def position_reference(segment: Quintic, tau: float) -> npt.NDArray[np.float64]:
    """``Quintic.position`` as it was: Horner's scheme on the coefficient rows."""
    if tau >= segment.duration:
        return segment.end[0].copy()
    t = max(tau, 0.0)
    c = segment.coefficients
    p: npt.NDArray[np.float64] = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
    return p


def exp_so3_reference(r: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``exp_so3`` as it was: Rodrigues' formula on arrays."""
    v = np.asarray(r, dtype=np.float64)
    theta = float(np.linalg.norm(v))
    K = hat(v)
    sinc = _series(theta * theta, 1, False) if theta < _SERIES_BELOW else math.sin(theta) / theta
    result: npt.NDArray[np.float64] = np.eye(3) + sinc * K + _a(theta) * (K @ K)
    return result


def integrate_reference(drive: OmniDrive, pose: Any, increments: Any) -> npt.NDArray[np.float64]:
    start = _pose(pose, "pose")
    bx, by, dtheta = drive.body_twist(increments)
    heading = start[2] + 0.5 * dtheta
    c, s = math.cos(heading), math.sin(heading)
    result: npt.NDArray[np.float64] = start + np.array([c * bx - s * by, s * bx + c * by, dtheta])
    return result


def increments_reference(drive: OmniDrive, a: Any, b: Any) -> npt.NDArray[np.float64]:
    start = _pose(a, "pose_from")
    end = _pose(b, "pose_to")
    dx, dy, dtheta = end - start
    heading = start[2] + 0.5 * dtheta
    c, s = math.cos(heading), math.sin(heading)
    result: npt.NDArray[np.float64] = drive.jacobian @ np.array(
        [c * dx + s * dy, -s * dx + c * dy, dtheta]
    )
    return result


# ------------------------------------------------------------------------------ the tests
def test_quintic_position_is_the_array_horner_bit_for_bit() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(3000):
        n = int(rng.integers(1, 5))
        segment = Quintic.between(
            rng.normal(size=n),
            rng.normal(size=n),
            float(rng.uniform(0.01, 5.0)),
            v0=rng.normal(size=n),
            a0=rng.normal(size=n),
        )
        for tau in (-0.1, 0.0, *rng.uniform(0.0, 1.1 * segment.duration, 5), segment.duration):
            got = segment.position(float(tau))
            want = position_reference(segment, float(tau))
            assert got.dtype == want.dtype and got.shape == want.shape
            assert np.array_equal(got, want), (tau, got - want)


def test_exp_so3_is_the_array_rodrigues_bit_for_bit() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for scale in (0.0, 1e-9, 1e-4, 0.05, 0.099, 0.1, 1.0, 3.1):
        for _ in range(500):
            r = rng.normal(size=3) * scale
            assert np.array_equal(exp_so3(r), exp_so3_reference(r)), r
    assert np.array_equal(exp_so3([math.pi, 0.0, 0.0]), exp_so3_reference([math.pi, 0.0, 0.0]))


def test_omni_odometry_step_and_increments_bit_for_bit() -> None:
    drive = OmniDrive.from_robot(load_robot("smartpal5"))
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(3000):
        pose = rng.normal(size=3) * 3.0
        to = pose + rng.normal(size=3) * 1e-3
        wheels = rng.normal(size=drive.n_wheels) * 1e-2
        as_tuple = tuple(pose.tolist())
        assert np.array_equal(
            drive.integrate(pose, wheels), integrate_reference(drive, pose, wheels)
        )
        assert np.array_equal(
            drive.integrate(as_tuple, wheels), integrate_reference(drive, as_tuple, wheels)
        )
        assert np.array_equal(
            drive.wheel_increments(pose, to), increments_reference(drive, pose, to)
        )
        floats = drive.step_pose(*as_tuple, wheels)
        assert all(type(v) is float for v in floats)
        assert np.array_equal(np.array(floats), integrate_reference(drive, pose, wheels))
    with pytest.raises(ValueError, match="expected a pose"):
        drive.integrate([0.0, 0.0], np.zeros(drive.n_wheels))


def test_kept_references_are_a_fresh_sample_every_cycle() -> None:
    """The references given again while settled equal a sample computed afresh, through a
    hand target, an axis target, the settled times between them and a retarget after."""
    component = started()
    goal = transform((0.5, -0.2, 1.0), rot((0, 0, 1), 30))
    settled_cycles = 0
    for k in range(1, 1400):
        now = k * 0.001
        if k == 10:
            feed(component.xyzR_R_final_in, now, hand_target(goal, 0.2))
        if k in (400, 1100):
            feed(component.odv_final_in, now, np.array([120.0 + k, -40.0, 15.0, 0.3]))
        if k == 700:
            feed(
                component.xyzR_L_final_in,
                now,
                hand_target(transform((0.3, 0.3, 0.8), LEFT0[:3, :3]), 0.15),
            )
        component.execute(now)
        generator = component.generator
        assert generator is not None
        poses, axes = generator.sample(now)
        assert np.array_equal(
            out(component.xyzR_ref_out), poses_to_port(LAYOUTS["xyzR_ref_out"], poses)
        )
        assert np.array_equal(out(component.redun_ref_out), from_si(LAYOUTS["redun_ref_out"], axes))
        settled_cycles += generator.poses_settled(now) and generator.axes_settled(now)
    assert 300 < settled_cycles < 1300  # both kinds of cycle were compared
    right, _ = hands(component)
    assert np.array_equal(right[:3, 3], goal[:3, 3])  # arrived, and kept since
