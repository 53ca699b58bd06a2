"""TrajectoryCalculation: quintic time law, SO(3) geodesic, retargeting, hold, flag, bad input."""

from __future__ import annotations

import logging
import math

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from redundancy.components.ports import port_catalog
from redundancy.components.quintic import Quintic, time_law
from redundancy.components.trajectory import TrajectoryCalculation
from redundancy.components.trajectory_channels import LinearChannel, RotationChannel
from redundancy.components.trajectory_so3 import body_rates, exp_so3, log_so3, orthonormalize
from redundancy.model import load_robot
from redundancy.model.ports import pose_to_final_target, transforms_to_xyzr, xyzr_to_transforms
from redundancy.rtc import ComponentState, InPort, OutPort, TimedDoubleSeq, default_registry

ROBOT = load_robot()
LAYOUTS = port_catalog(ROBOT).ports("TrajectoryCalculation")
REDUN = LAYOUTS["redun_ref_out"]
DT = 0.001

finite = st.floats(-2.0, 2.0, allow_nan=False)
vectors = st.tuples(finite, finite, finite)


def feed(port: InPort[TimedDoubleSeq], now: float, values: npt.ArrayLike) -> None:
    port.receive(TimedDoubleSeq(now, values), now, now)


def out(port: OutPort[TimedDoubleSeq]) -> np.ndarray:
    last = port.last
    assert last is not None
    return np.asarray(last.value.data)


def rot(axis: tuple[float, float, float], angle_deg: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    return exp_so3(a / np.linalg.norm(a) * math.radians(angle_deg))


def transform(position_m: tuple[float, float, float], R: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = position_m
    return T


RIGHT0 = transform((0.4, -0.3, 0.9), rot((0, 1, 0), 90))
LEFT0 = transform((0.4, 0.3, 0.9), rot((1, 0, 1), 60))
REDUN0 = np.array([100.0, -50.0, 10.0, 0.0, 20.0, 0.0, 30.0, -30.0])  # mm, deg


def trajectory(min_time_s: float = 0.1) -> TrajectoryCalculation:
    component = TrajectoryCalculation("TrajectoryCalculation")
    component.configure({"min_time_s": min_time_s})
    component.initialize()
    component.activate()
    return component


def started(now: float = 0.0) -> TrajectoryCalculation:
    component = trajectory()
    feed(component.xyzR_cur_in, now, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    feed(component.redun_cur_in, now, REDUN0)
    component.execute(now)
    return component


def hand_target(T: np.ndarray, time: float) -> np.ndarray:
    return pose_to_final_target(LAYOUTS["xyzR_R_final_in"], T, time)


def hands(component: TrajectoryCalculation) -> tuple[np.ndarray, np.ndarray]:
    return xyzr_to_transforms(LAYOUTS["xyzR_ref_out"], out(component.xyzR_ref_out))


# ------------------------------------------------------------------------ quintic
@settings(max_examples=50)
@given(vectors, vectors, vectors, vectors, st.floats(0.05, 5.0))
def test_quintic_meets_general_boundary_conditions(
    p0: tuple[float, ...],
    v0: tuple[float, ...],
    a0: tuple[float, ...],
    p1: tuple[float, ...],
    T: float,
) -> None:
    q = Quintic.between(p0, p1, T, v0=v0, a0=a0, v1=(0.1, 0.0, -0.2), a1=(0.0, 0.3, 0.0))
    scale = 1.0 + 1.0 / T**2
    for tau, expected in (
        (0.0, (p0, v0, a0)),
        (T * (1 - 1e-12), (p1, (0.1, 0, -0.2), (0, 0.3, 0))),
    ):
        for value, want in zip(q.evaluate(tau), expected, strict=True):
            np.testing.assert_allclose(value, want, atol=1e-6 * scale)
    # velocity and acceleration are the derivatives of position (central differences)
    tau, h = 0.37 * T, 1e-5 * T
    p_plus, v_plus, _ = q.evaluate(tau + h)
    p_minus, v_minus, _ = q.evaluate(tau - h)
    _, v, a = q.evaluate(tau)
    np.testing.assert_allclose((p_plus - p_minus) / (2 * h), v, rtol=1e-6, atol=1e-6 * scale)
    np.testing.assert_allclose((v_plus - v_minus) / (2 * h), a, rtol=1e-6, atol=1e-5 * scale)


def test_quintic_from_rest_is_the_time_law_and_clamps_outside() -> None:
    q = Quintic.between([1.0, -2.0], [3.0, 2.0], 2.0)
    for u in np.linspace(0, 1, 11):
        s, ds, dds = time_law(u)
        p, v, a = q.evaluate(2.0 * u)
        np.testing.assert_allclose(p, [1.0 + 2.0 * s, -2.0 + 4.0 * s], atol=1e-12)
        np.testing.assert_allclose(v, np.array([2.0, 4.0]) * ds / 2.0, atol=1e-12)
        np.testing.assert_allclose(a, np.array([2.0, 4.0]) * dds / 4.0, atol=1e-12)
    p, v, a = q.evaluate(5.0)
    assert list(p) == [3.0, 2.0] and not v.any() and not a.any()
    assert list(q.evaluate(-1.0)[0]) == [1.0, -2.0]
    with pytest.raises(ValueError):
        Quintic.between([0.0], [1.0], 0.0)


# ------------------------------------------------------------------------- SO(3)
@settings(max_examples=50)
@given(vectors, st.floats(0.0, 3.14))
def test_log_inverts_exp(axis: tuple[float, float, float], angle: float) -> None:
    a = np.asarray(axis)
    if np.linalg.norm(a) < 1e-3:
        a = np.array([0.0, 0.0, 1.0])
    r = a / np.linalg.norm(a) * angle
    np.testing.assert_allclose(log_so3(exp_so3(r)), r, atol=1e-9)


@pytest.mark.parametrize("size", [1e-5, 0.05, 1.0, 3.0])
def test_body_rates_are_the_derivatives_of_the_rotation(size: float) -> None:
    rng = np.random.default_rng(5)
    r0 = rng.normal(size=3)
    r0 *= size / np.linalg.norm(r0)
    dr, ddr = rng.normal(size=3), rng.normal(size=3)

    def rotation(t: float) -> np.ndarray:
        return exp_so3(r0 + dr * t + 0.5 * ddr * t * t)

    def omega(t: float, h: float = 1e-5) -> np.ndarray:
        W = rotation(t).T @ (rotation(t + h) - rotation(t - h)) / (2 * h)
        return np.array([W[2, 1], W[0, 2], W[1, 0]])

    w, alpha = body_rates(r0, dr, ddr)
    np.testing.assert_allclose(w, omega(0.0), atol=1e-7)
    np.testing.assert_allclose(alpha, (omega(1e-4) - omega(-1e-4)) / 2e-4, atol=1e-5)


def test_rotation_follows_the_geodesic() -> None:
    R0, R1 = rot((0, 1, 0), 90), rot((1, 2, 3), 170) @ rot((0, 1, 0), 90)
    channel = RotationChannel(R0)
    channel.retarget(1.0, R1, 2.0)
    full = log_so3(R0.T @ R1)
    axis = full / np.linalg.norm(full)
    for t in np.linspace(1.0, 3.0, 41)[1:]:
        R, _, _ = channel.state(float(t))
        relative = log_so3(R0.T @ R)
        s, _, _ = time_law((t - 1.0) / 2.0)
        np.testing.assert_allclose(relative, s * full, atol=1e-9)  # on the great circle
        if s > 1e-6:
            np.testing.assert_allclose(relative / np.linalg.norm(relative), axis, atol=1e-9)
    np.testing.assert_allclose(channel.state(3.0)[0], R1, atol=1e-12)
    assert not channel.state(3.0)[1].any()


def test_retargeting_is_continuous_in_position_velocity_and_acceleration() -> None:
    linear = LinearChannel([0.0, 0.0, 0.0])
    linear.retarget(0.0, [1.0, -1.0, 0.5], 2.0)
    rotation = RotationChannel(np.eye(3))
    rotation.retarget(0.0, rot((1, 0, 0), 120), 2.0)
    switch = 0.8
    before = linear.state(switch), rotation.state(switch)
    linear.retarget(switch, [-0.5, 0.2, 0.1], 1.5)
    rotation.retarget(switch, rot((0, 0, 1), -90), 1.5)
    after = linear.state(switch), rotation.state(switch)
    for old, new in zip(before, after, strict=True):
        for a, b in zip(old, new, strict=True):
            np.testing.assert_allclose(a, b, atol=1e-12)
    assert np.linalg.norm(before[0][1]) > 0.1 and np.linalg.norm(before[1][1]) > 0.1
    np.testing.assert_allclose(linear.state(2.3)[0], [-0.5, 0.2, 0.1])
    np.testing.assert_allclose(rotation.state(2.3)[0], rot((0, 0, 1), -90), atol=1e-12)


# ---------------------------------------------------------------------- component
def test_ports_and_registration() -> None:
    assert default_registry.get("TrajectoryCalculation") is TrajectoryCalculation
    component = TrajectoryCalculation("t")
    assert set(component.in_ports) == {
        "xyzR_cur_in",
        "redun_cur_in",
        "xyzR_R_final_in",
        "xyzR_L_final_in",
        "odv_final_in",
        "relbow_final_in",
        "lelbow_final_in",
        "waist_final_in",
    }
    assert set(component.out_ports) == {"xyzR_ref_out", "redun_ref_out", "plan_flag_out"}


def test_nothing_until_both_current_values_then_hold_without_following() -> None:
    component = trajectory()
    component.execute(0.0)
    feed(component.xyzR_cur_in, 0.01, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    component.execute(0.01)
    assert component.xyzR_ref_out.last is None and component.redun_ref_out.last is None
    feed(component.redun_cur_in, 0.02, REDUN0)
    component.execute(0.02)
    right, left = hands(component)
    np.testing.assert_allclose(right, RIGHT0, atol=1e-12)
    np.testing.assert_allclose(left, LEFT0, atol=1e-12)
    np.testing.assert_allclose(out(component.redun_ref_out), REDUN0, atol=1e-12)
    # the robot moves (tracking error): the references stay where they were captured
    moved = transform((0.5, -0.3, 0.8), rot((0, 1, 0), 80))
    feed(component.xyzR_cur_in, 0.03, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], moved, LEFT0))
    feed(component.redun_cur_in, 0.03, REDUN0 + 5.0)
    for k in range(3, 10):
        component.execute(0.01 * k)
    np.testing.assert_allclose(hands(component)[0], RIGHT0, atol=1e-12)
    np.testing.assert_allclose(out(component.redun_ref_out), REDUN0, atol=1e-12)


def test_plan_flag_is_the_time_since_the_start() -> None:
    component = trajectory()
    for k in range(3):
        component.execute(2.0 + 0.01 * k)  # no current values yet: no clock for the planner
        assert component.plan_flag_out.last is None
    feed(component.xyzR_cur_in, 2.02, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    feed(component.redun_cur_in, 2.02, REDUN0)
    for k in range(3, 8):
        component.execute(2.0 + 0.01 * k)
        assert out(component.plan_flag_out) == pytest.approx([0.01 * (k - 3)])
        assert component.plan_flag_out.last is not None
        assert component.plan_flag_out.last.stamp == 2.0 + 0.01 * k
    component.deactivate()
    component.activate()
    written = component.plan_flag_out.write_count
    component.execute(7.0)
    assert component.plan_flag_out.write_count == written  # not started again yet
    feed(component.xyzR_cur_in, 7.0, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    feed(component.redun_cur_in, 7.0, REDUN0)
    component.execute(7.01)
    assert list(out(component.plan_flag_out)) == [0.0]


def test_a_hand_target_is_reached_by_the_quintic_in_its_time() -> None:
    component = started(0.0)
    goal = transform((0.5, -0.2, 1.0), rot((0, 0, 1), 30) @ RIGHT0[:3, :3])
    feed(component.xyzR_R_final_in, 0.0, hand_target(goal, 1.0))
    positions = []
    for k in range(1, 1201):
        component.execute(k * DT)
        right, left = hands(component)
        positions.append(right[:3, 3])
        np.testing.assert_allclose(left, LEFT0, atol=1e-12)
        if k == 501:  # the segment started at the first cycle (k = 1): half way in time and space
            np.testing.assert_allclose(right[:3, 3], (RIGHT0[:3, 3] + goal[:3, 3]) / 2, atol=1e-9)
    np.testing.assert_allclose(hands(component)[0], goal, atol=1e-9)
    velocity = np.diff(np.array(positions), axis=0) / DT
    assert np.abs(velocity[990:1000]).max() < 1e-3  # arrives at rest (m/s) …
    assert not velocity[1000:].any()  # … and stays exactly there


def test_retargeting_mid_motion_has_no_jump_in_the_output() -> None:
    component = started(0.0)
    feed(
        component.xyzR_R_final_in,
        0.0,
        hand_target(transform((0.7, -0.3, 0.9), RIGHT0[:3, :3]), 1.0),
    )
    feed(component.odv_final_in, 0.0, [400.0, -50.0, 40.0, 1.0])
    series: list[np.ndarray] = []
    for k in range(1, 1301):
        now = k * DT
        if k == 400:
            target = transform((0.5, -0.1, 1.1), rot((1, 0, 0), 40) @ RIGHT0[:3, :3])
            feed(component.xyzR_R_final_in, now, hand_target(target, 0.8))
            feed(component.odv_final_in, now, [0.0, 200.0, -30.0, 0.8])
        component.execute(now)
        right, _ = hands(component)
        redun = out(component.redun_ref_out)
        series.append(
            np.concatenate(
                [right[:3, 3] * 1e3, log_so3(RIGHT0[:3, :3].T @ right[:3, :3]), redun[:3]]
            )
        )
    x = np.array(series)
    # third differences / dt³ estimate the jerk, which is bounded on either side of the switch;
    # a jump Δa in acceleration would add Δa/dt there (Δv in velocity: Δv/dt²)
    jerk = np.abs(np.diff(x, n=3, axis=0)) / DT**3
    around = jerk[390:410].max(axis=0)
    elsewhere = np.maximum(jerk[:385].max(axis=0), jerk[415:].max(axis=0))
    assert (around <= 1.5 * elsewhere + 1e-6).all()
    # the switch came while moving and accelerating (hand x and vehicle x, mm/s and mm/s²)
    velocity = np.abs(np.diff(x, axis=0))[398, [0, 6]] / DT
    acceleration = np.abs(np.diff(x, n=2, axis=0))[397, [0, 6]] / DT**2
    assert velocity.min() > 300.0 and acceleration.min() > 500.0
    # and the switch really changed the motion
    assert np.abs(x[-1, :3] - np.array([500.0, -100.0, 1100.0])).max() < 1e-6


def test_axes_channels_and_dummy_passthrough() -> None:
    component = started(0.0)
    feed(component.relbow_final_in, 0.0, [-45.0, 0.5])
    feed(component.lelbow_final_in, 0.0, [10.0, 0.2])
    feed(component.waist_final_in, 0.0, [3.0, 40.0, -2.0, 0.5])
    component.execute(DT)  # the segments start here
    component.execute(2 * DT)
    redun = out(component.redun_ref_out)
    assert redun[REDUN.index("waist_rx")] == pytest.approx(3.0, abs=1e-12)  # at once
    assert redun[REDUN.index("waist_rz")] == pytest.approx(-2.0, abs=1e-12)
    assert 20.0 < redun[REDUN.index("waist_ry")] < 20.01  # starts slowly from 20°
    component.execute(0.6)
    redun = out(component.redun_ref_out)
    expected = dict(zip(REDUN.fields, REDUN0, strict=True))
    expected.update(right_elbow=-45.0, left_elbow=10.0, waist_rx=3.0, waist_ry=40.0, waist_rz=-2.0)
    np.testing.assert_allclose(redun, [expected[f] for f in REDUN.fields], atol=1e-9)


def test_targets_before_the_start_wait_for_it() -> None:
    component = trajectory()
    feed(component.relbow_final_in, 0.0, [0.0, 1.0])
    component.execute(0.0)
    component.execute(0.5)
    feed(component.xyzR_cur_in, 0.5, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    feed(component.redun_cur_in, 0.5, REDUN0)
    component.execute(1.0)  # start: the elbow segment starts now, from the captured 30°
    assert out(component.redun_ref_out)[REDUN.index("right_elbow")] == pytest.approx(30.0)
    component.execute(1.5)
    assert out(component.redun_ref_out)[REDUN.index("right_elbow")] == pytest.approx(15.0)
    component.execute(2.0)
    assert out(component.redun_ref_out)[REDUN.index("right_elbow")] == pytest.approx(0.0)


def test_bad_targets_are_ignored_and_the_motion_goes_on(caplog: pytest.LogCaptureFixture) -> None:
    component = started(0.0)
    feed(component.relbow_final_in, 0.0, [60.0, 1.0])
    component.execute(0.1)
    reference = TrajectoryCalculation("reference")
    reference.initialize()
    reference.activate()
    feed(reference.xyzR_cur_in, 0.0, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    feed(reference.redun_cur_in, 0.0, REDUN0)
    reference.execute(0.0)
    feed(reference.relbow_final_in, 0.0, [60.0, 1.0])
    reference.execute(0.1)
    skewed = hand_target(RIGHT0, 1.0)
    skewed[3] += 1e-3  # R00: not orthonormal
    mirrored = hand_target(transform((0.4, -0.3, 0.9), np.diag([1.0, 1.0, -1.0])), 1.0)
    bad: list[tuple[str, npt.ArrayLike]] = [
        ("relbow_final_in", [math.nan, 1.0]),
        ("relbow_final_in", [10.0, 0.0]),  # time 0: never a jump
        ("relbow_final_in", [10.0, -1.0]),
        ("odv_final_in", [0.0, 0.0, 1.0]),  # one value short
        ("xyzR_R_final_in", skewed),
        ("xyzR_L_final_in", mirrored),
        ("waist_final_in", [0.0, math.inf, 0.0, 1.0]),
    ]
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        for k, (port, value) in enumerate(bad, start=2):
            feed(component.in_ports[port], 0.1 * k, value)
            component.execute(0.1 * k)
            reference.execute(0.1 * k)
            np.testing.assert_array_equal(
                out(component.redun_ref_out), out(reference.redun_ref_out)
            )
            np.testing.assert_array_equal(out(component.xyzR_ref_out), out(reference.xyzR_ref_out))
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == len(bad)
    assert "NaN" in warnings[0] and "≤ 0" in warnings[1] and "≤ 0" in warnings[2]
    assert "expected 4 values" in warnings[3] and "orthonormal" in warnings[4]
    assert "determinant" in warnings[5]
    assert component.state is ComponentState.ACTIVE


def test_a_too_short_time_is_raised_to_the_minimum(caplog: pytest.LogCaptureFixture) -> None:
    component = started(0.0)
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        feed(component.relbow_final_in, 0.0, [40.0, 0.01])
        component.execute(0.0)
    assert "raised to min_time_s" in caplog.text
    component.execute(0.05)
    assert out(component.redun_ref_out)[REDUN.index("right_elbow")] == pytest.approx(35.0)
    component.execute(0.1)
    assert out(component.redun_ref_out)[REDUN.index("right_elbow")] == pytest.approx(40.0)


def test_a_nearly_orthonormal_target_is_projected_onto_so3() -> None:
    component = started(0.0)
    R = RIGHT0[:3, :3] + 1e-7 * np.ones((3, 3))
    target = transform((0.4, -0.3, 0.9), R)
    feed(component.xyzR_R_final_in, 0.0, hand_target(target, 0.5))
    component.execute(0.001)
    component.execute(1.0)
    right, _ = hands(component)
    np.testing.assert_allclose(right[:3, :3].T @ right[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(right[:3, :3], orthonormalize(R), atol=1e-12)


def test_a_target_at_rest_starts_from_the_measured_value() -> None:
    """The robot drifted from the held reference (an uncontrolled arm carried by the vehicle): the
    next target starts from where the robot is, and moving channels are not rebased."""
    component = started(0.0)
    drifted = transform((0.2, -0.4, 0.7), RIGHT0[:3, :3])
    feed(component.xyzR_cur_in, 0.01, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], drifted, LEFT0))
    feed(component.redun_cur_in, 0.01, REDUN0 + 3.0)
    component.execute(0.01)
    np.testing.assert_allclose(hands(component)[0], RIGHT0, atol=1e-12)  # held until a target
    goal = transform((0.3, -0.4, 0.7), RIGHT0[:3, :3])
    feed(component.xyzR_R_final_in, 0.02, hand_target(goal, 1.0))
    component.execute(0.02)
    np.testing.assert_allclose(hands(component)[0], drifted, atol=1e-9)  # from the robot
    # while it moves, a newer measured value does not restart it
    feed(component.xyzR_cur_in, 0.03, transforms_to_xyzr(LAYOUTS["xyzR_cur_in"], RIGHT0, LEFT0))
    component.execute(0.03)
    feed(component.xyzR_R_final_in, 0.04, hand_target(goal, 1.0))
    component.execute(0.04)
    assert np.linalg.norm(hands(component)[0][:3, 3] - drifted[:3, 3]) < 1e-3
