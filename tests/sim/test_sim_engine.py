"""Simulator: high-gain imposition, dynamic tracking and stability, vehicle pose, validation."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="mujoco==4.0.1 is not installed (.venv/bin/pip install mujoco==4.0.1)"
)

from redundancy.sim import Simulator, sim_joints  # noqa: E402

N_REAL = sim_joints().n_real

FloatArray = npt.NDArray[np.float64]

# Dynamic-mode tracking tolerance documented in docs/simulator.md (measured: ~6e-5 rad).
DYNAMIC_TRACKING_TOL_RAD = 2e-4
DYNAMIC_VEHICLE_TOL_M = 5e-5


def finite_limits(sim: Simulator) -> tuple[FloatArray, FloatArray]:
    lower, upper = sim.joint_limits
    return np.where(np.isfinite(lower), lower, -3.0), np.where(np.isfinite(upper), upper, 3.0)


def random_in_limits(sim: Simulator, rng: np.random.Generator) -> FloatArray:
    lower, upper = finite_limits(sim)
    return rng.uniform(lower, upper)


def test_joint_names_and_initial_state(high_gain: Simulator) -> None:
    assert len(high_gain.joint_names) == N_REAL == 23
    assert high_gain.joint_names[0] == "waist_lower"
    assert high_gain.joint_names[20] == "gripper"
    assert high_gain.time == 0.0
    np.testing.assert_array_equal(high_gain.q_cur(), np.zeros(N_REAL))
    assert high_gain.vehicle_pose() == (0.0, 0.0, 0.0)


def test_high_gain_reproduces_reference_exactly(high_gain: Simulator) -> None:
    rng = np.random.default_rng(4)
    for k in range(1, 51):
        q = random_in_limits(high_gain, rng)
        dq = rng.normal(size=N_REAL)
        dt = 0.005 if k % 2 else 0.001
        time_before = high_gain.time
        high_gain.step(q, dq, rng.normal(size=N_REAL), dt)
        np.testing.assert_allclose(high_gain.q_cur(), q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(high_gain.dq_cur(), dq, rtol=0, atol=1e-12)
        assert high_gain.time == pytest.approx(time_before + dt, abs=1e-12)
    assert high_gain.limit_clamps == 0
    # the imposed state is what the kinematics show: both thumbs carry the gripper value
    q_model = high_gain.data.qpos
    model = high_gain.model
    for thumb in ("r_gripper_thumb_joint", "l_gripper_thumb_joint"):
        assert q_model[model.jnt_qposadr[model.joint(thumb).id]] == pytest.approx(q[20], abs=1e-12)


def test_high_gain_clamps_to_joint_ranges(high_gain: Simulator) -> None:
    lower, upper = high_gain.joint_limits
    q = np.zeros(N_REAL)
    q[1] = upper[1] + 0.5  # lumbar upper beyond its limit
    q[5] = lower[5] - 0.5  # right elbow beyond its limit
    q[16] = 40.0  # a wheel: continuous, never clamped
    high_gain.step(q, None, None, 0.001)
    cur = high_gain.q_cur()
    assert cur[1] == upper[1] and cur[5] == lower[5] and cur[16] == 40.0
    assert high_gain.limit_clamps == 1


def test_vehicle_pose_is_applied(high_gain: Simulator) -> None:
    x, y, theta = 1.2, -0.7, 0.9
    high_gain.set_vehicle_pose(x, y, theta)
    assert high_gain.vehicle_pose() == pytest.approx((x, y, theta), abs=1e-15)
    pos, rot = high_gain.body_pose("base_link")
    c, s = math.cos(theta), math.sin(theta)
    np.testing.assert_allclose(pos, (x, y, 0.0), atol=1e-12)
    np.testing.assert_allclose(rot, [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], atol=1e-12)
    pos, _ = high_gain.body_pose("l_gripper_link")
    expected = (x + c * -0.025 - s * 0.2, y + s * -0.025 + c * 0.2, 0.5405)
    np.testing.assert_allclose(pos, expected, atol=1e-9)
    # kept by later steps, and reported by the simulation state
    high_gain.step(np.zeros(N_REAL), None, None, 0.002)
    assert high_gain.vehicle_pose() == pytest.approx((x, y, theta), abs=1e-15)


def test_reset_restores_the_initial_state(high_gain: Simulator) -> None:
    q = np.full(N_REAL, 0.1)
    q[0] = -0.1  # the lower waist joint only leans backwards
    high_gain.step(q, None, None, 0.01)
    high_gain.set_vehicle_pose(1.0, 2.0, 3.0)
    high_gain.reset()
    assert high_gain.time == 0.0
    np.testing.assert_array_equal(high_gain.q_cur(), np.zeros(N_REAL))
    assert high_gain.vehicle_pose() == (0.0, 0.0, 0.0)
    high_gain.reset(q=q, vehicle_pose=(0.5, 0.0, 0.0))
    np.testing.assert_allclose(high_gain.q_cur(), q, atol=1e-15)
    assert high_gain.body_pose("base_link")[0][0] == pytest.approx(0.5)


@pytest.mark.parametrize("dt", [0.001, 0.01])
def test_dynamic_tracks_a_slow_sinusoid(dynamic: Simulator, dt: float) -> None:
    """All joints and the vehicle follow q = c + a (1 − cos ωt) / 2 at 0.25 Hz for 3 s."""
    lower, upper = finite_limits(dynamic)
    centre = 0.5 * (lower + upper)
    amp = 0.3 * (upper - lower) / 2.0
    amp[16:20] = 2.0  # wheels: ±2 rad swings around the centre
    vehicle_amp = np.array([0.5, 0.2, 0.4])  # m, m, rad
    w = 2.0 * math.pi * 0.25
    dynamic.reset(q=centre)
    worst = worst_vehicle = 0.0
    for k in range(round(3.0 / dt)):
        t = (k + 1) * dt
        c, s = math.cos(w * t), math.sin(w * t)
        q = centre + amp * (1.0 - c) / 2.0
        dq = amp * w * s / 2.0
        ddq = amp * w * w * c / 2.0
        pose = vehicle_amp * (1.0 - c)
        dynamic.set_vehicle_pose(
            *pose,
            velocity=tuple(vehicle_amp * w * s),
            acceleration=tuple(vehicle_amp * w * w * c),
        )
        dynamic.step(q, dq, ddq, dt)
        assert dynamic.time == pytest.approx(t, abs=1e-9)
        worst = max(worst, float(np.max(np.abs(dynamic.q_cur() - q))))
        worst_vehicle = max(worst_vehicle, float(np.max(np.abs(dynamic.vehicle_pose() - pose))))
    assert np.all(np.isfinite(dynamic.data.qpos)) and np.all(np.isfinite(dynamic.data.qvel))
    assert worst < DYNAMIC_TRACKING_TOL_RAD
    assert worst_vehicle < DYNAMIC_VEHICLE_TOL_M


def test_dynamic_is_stable_under_step_targets_and_holds_against_gravity(
    dynamic: Simulator,
) -> None:
    """A large step of every target without feed-forward, then 3 s of holding a bent pose."""
    lower, upper = finite_limits(dynamic)
    target = np.where(np.isfinite(dynamic.joint_limits[1]), 0.9 * upper, 1.0)
    target[0] = 0.9 * lower[0]
    for _ in range(3000):
        dynamic.step(target, None, None, 0.001)
        assert np.all(np.isfinite(dynamic.data.qvel))
    assert np.max(np.abs(dynamic.q_cur() - target)) < 1e-4
    assert np.max(np.abs(dynamic.dq_cur())) < 1e-2
    assert dynamic.time == pytest.approx(3.0)


def test_dynamic_vehicle_follows_and_reset_teleports(dynamic: Simulator) -> None:
    dynamic.reset(vehicle_pose=(2.0, 1.0, -0.5))
    assert dynamic.vehicle_pose() == pytest.approx((2.0, 1.0, -0.5), abs=1e-15)
    dynamic.set_vehicle_pose(2.1, 1.0, -0.5)  # 10 cm step, no feed-forward
    for _ in range(1000):
        dynamic.step(np.zeros(N_REAL), None, None, 0.001)
    assert dynamic.vehicle_pose() == pytest.approx((2.1, 1.0, -0.5), abs=1e-6)


@pytest.mark.parametrize("mode", ["high_gain", "dynamic"])
def test_step_validates_its_arguments(mode: str) -> None:
    sim = Simulator(mode=mode)  # type: ignore[arg-type]
    q = np.zeros(N_REAL)
    with pytest.raises(ValueError, match="multiple"):
        sim.step(q, None, None, 0.0015)
    with pytest.raises(ValueError, match="multiple"):
        sim.step(q, None, None, 0.0)
    with pytest.raises(ValueError, match="23 values"):
        sim.step(np.zeros(22), None, None, 0.001)
    bad = q.copy()
    bad[3] = math.nan
    with pytest.raises(ValueError, match="non-finite"):
        sim.step(q, bad, None, 0.001)
    with pytest.raises(ValueError, match="finite"):
        sim.set_vehicle_pose(math.inf, 0.0, 0.0)
    assert sim.time == 0.0


def test_unknown_mode_is_rejected() -> None:
    with pytest.raises(ValueError, match="mode"):
        Simulator(mode="kinematic")  # type: ignore[arg-type]
