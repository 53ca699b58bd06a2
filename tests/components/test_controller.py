"""SmartPalController: real ↔ virtual conversion, odometry, rates, hold, bad input."""

from __future__ import annotations

import logging
import math

import numpy as np
import numpy.typing as npt
import pytest

from redundancy.components.controller import SmartPalController
from redundancy.components.controller_model import ControllerCore, FiniteDifference, JointMap
from redundancy.components.ports import port_catalog
from redundancy.kinematics.omni_drive import OmniDrive
from redundancy.model import RobotDescription, SlotKind, load_robot
from redundancy.rtc import (
    ComponentState,
    InPort,
    OutPort,
    ParameterError,
    TimedDoubleSeq,
    default_registry,
)

ROBOT: RobotDescription = load_robot()
LAYOUTS = port_catalog(ROBOT).ports("SmartPalController")
DUMMIES = list(ROBOT.slots_of_kind(SlotKind.DUMMY))
REAL_SLOTS = [i for i in range(ROBOT.n_slots) if i not in DUMMIES]
WAIST_RY = ROBOT.index("waist_ry")
LOWER, UPPER = ROBOT.real_index("waist_lower"), ROBOT.real_index("waist_upper")
GRIPPER = ROBOT.real_index("gripper")
VEHICLE = [ROBOT.index(n) for n in ("vehicle_x", "vehicle_y", "vehicle_theta")]


def random_virtual_si(rng: np.random.Generator) -> np.ndarray:
    """A random virtual model (SI) with the dummies at 0."""
    q = rng.uniform(-1.0, 1.0, ROBOT.n_slots)
    q[VEHICLE] = rng.uniform(-3.0, 3.0, 3)
    q[DUMMIES] = 0.0
    return q


def feed(port: InPort[TimedDoubleSeq], now: float, values: npt.ArrayLike) -> None:
    port.receive(TimedDoubleSeq(now, values), now, now)


def controller(**config: object) -> SmartPalController:
    component = SmartPalController("SmartPal_controller")
    component.configure(config)
    component.initialize()
    component.activate()
    return component


def out(port: OutPort[TimedDoubleSeq]) -> np.ndarray:
    last = port.last
    assert last is not None
    return np.asarray(last.value.data)


# --------------------------------------------------------------------- the pure model
def test_layouts_and_registration() -> None:
    assert default_registry.get("SmartPalController") is SmartPalController
    component = SmartPalController("c")
    assert set(component.in_ports) == {"q_cur_in", "q_arm_ref_in"}
    assert set(component.out_ports) == {"q_ref_out", "dq_ref_out", "ddq_ref_out", "q_cur_out"}
    assert len(LAYOUTS["q_cur_in"]) == 23 and len(LAYOUTS["q_arm_ref_in"]) == 23


def test_waist_coupling_numbers() -> None:
    joints = JointMap(ROBOT, OmniDrive.from_robot(ROBOT))
    q_virtual = np.zeros(ROBOT.n_slots)
    q_virtual[WAIST_RY] = math.radians(30.0)
    q_real = joints.real_of(q_virtual, np.zeros(ROBOT.n_real))
    assert math.degrees(q_real[LOWER]) == pytest.approx(-10.0, abs=1e-12)
    assert math.degrees(q_real[UPPER]) == pytest.approx(40.0, abs=1e-12)
    # read back: the net pitch lower + upper, also when the joints do not follow the coupling
    q_real = np.zeros(ROBOT.n_real)
    q_real[LOWER], q_real[UPPER] = -0.1, 0.4
    assert joints.virtual_of(q_real, np.zeros(3))[WAIST_RY] == pytest.approx(0.3, abs=1e-15)
    q_real[LOWER], q_real[UPPER] = 0.2, 0.1
    assert joints.virtual_of(q_real, np.zeros(3))[WAIST_RY] == pytest.approx(0.3, abs=1e-15)


def test_neck_arms_and_dummies_map_one_to_one() -> None:
    joints = JointMap(ROBOT, OmniDrive.from_robot(ROBOT))
    rng = np.random.default_rng(1)
    q_virtual = random_virtual_si(rng)
    q_real = joints.real_of(q_virtual, np.zeros(ROBOT.n_real))
    for name in ("neck_j1", "neck_j2", "right_j1", "right_j7", "left_j4"):
        assert q_real[ROBOT.real_index(name)] == q_virtual[ROBOT.index(name)]
    back = joints.virtual_of(q_real, q_virtual[VEHICLE])
    assert (back[DUMMIES] == 0.0).all()
    assert list(joints.free) == [GRIPPER]
    assert sorted(joints.wheels) == [ROBOT.real_index(f"odv_j{i}") for i in range(1, 5)]


def test_virtual_real_virtual_round_trip_over_many_steps() -> None:
    """Targets → real targets → (imposed) measurements → virtual: exact, vehicle included."""
    rng = np.random.default_rng(2)
    core = ControllerCore(ROBOT, initial_pose=(0.5, -0.2, 0.3))
    core.measure(np.zeros(ROBOT.n_real))
    target = core.measure(np.zeros(ROBOT.n_real))
    worst = 0.0
    for _ in range(2000):
        step = rng.uniform(-0.01, 0.01, ROBOT.n_slots)
        step[DUMMIES] = 0.0
        target = target + step
        real = core.command(target, 0.01).q
        current = core.measure(real)
        worst = max(worst, float(np.abs(current - target).max()))
    assert worst < 1e-9
    # a large jump in one step too (the conversion is exact, not a small-step approximation)
    target = random_virtual_si(rng)
    np.testing.assert_allclose(core.measure(core.command(target, 0.01).q), target, atol=1e-9)


def test_finite_differences() -> None:
    fd = FiniteDifference(2)
    dq, ddq = fd.update(np.array([1.0, 2.0]), None)
    assert (dq == 0).all() and (ddq == 0).all()
    dq, ddq = fd.update(np.array([1.1, 2.0]), 0.1)
    np.testing.assert_allclose(dq, [1.0, 0.0])
    np.testing.assert_allclose(ddq, [10.0, 0.0])
    dq, ddq = fd.update(np.array([1.3, 1.9]), 0.1)
    np.testing.assert_allclose(dq, [2.0, -1.0])
    np.testing.assert_allclose(ddq, [10.0, -10.0])


# ------------------------------------------------------------------------ the component
def high_gain_loop(
    component: SmartPalController, targets: list[np.ndarray], dt: float, q0: np.ndarray
) -> list[np.ndarray]:
    """Run the controller with a simulator that imposes q_ref_out; q_cur_out of each cycle."""
    q_cur = q0
    seen = []
    for k, target in enumerate(targets):
        now = k * dt
        feed(component.q_cur_in, now, q_cur)
        feed(component.q_arm_ref_in, now, target)
        component.execute(now)
        seen.append(out(component.q_cur_out))
        q_cur = out(component.q_ref_out)
    return seen


def test_component_round_trip_in_port_units() -> None:
    rng = np.random.default_rng(3)
    layout = LAYOUTS["q_arm_ref_in"]
    component = controller(period_s=0.01)
    start = np.zeros(ROBOT.n_slots)
    targets = []
    for _ in range(1000):
        step = rng.uniform(-0.005, 0.005, ROBOT.n_slots)
        step[DUMMIES] = 0.0
        start = start + step
        targets.append(start * layout.scale_from_si)
    seen = high_gain_loop(component, targets, 0.01, np.zeros(ROBOT.n_real))
    errors = [np.abs(seen[k + 1] - targets[k])[REAL_SLOTS].max() for k in range(len(targets) - 1)]
    assert max(errors) < 1e-9  # mm and degrees
    assert all((s[DUMMIES] == 0.0).all() for s in seen)


def test_nothing_is_written_before_the_first_current_joints() -> None:
    component = controller()
    feed(component.q_arm_ref_in, 0.0, np.zeros(ROBOT.n_slots))
    component.execute(0.0)
    for port in component.out_ports.values():
        assert port.last is None


def test_holds_the_first_current_joints_until_a_target_arrives() -> None:
    rng = np.random.default_rng(4)
    q0 = rng.uniform(-0.5, 0.5, ROBOT.n_real)
    component = controller(period_s=0.01)
    feed(component.q_cur_in, 0.0, q0)
    component.execute(0.0)
    np.testing.assert_array_equal(out(component.q_ref_out), q0)
    feed(component.q_cur_in, 0.01, q0 + 0.01)  # the robot sags: the hold does not follow
    component.execute(0.01)
    np.testing.assert_array_equal(out(component.q_ref_out), q0)
    assert (out(component.dq_ref_out) == 0).all() and (out(component.ddq_ref_out) == 0).all()
    # the current virtual model is reported meanwhile
    current = out(component.q_cur_out)
    ry = math.degrees(q0[LOWER] + 0.01 + q0[UPPER] + 0.01)
    assert current[WAIST_RY] == pytest.approx(ry, abs=1e-12)


def test_initial_vehicle_pose_is_the_odometry_start() -> None:
    component = controller(initial_vehicle_pose=[1.5, -0.25, math.pi / 2])
    feed(component.q_cur_in, 0.0, np.full(ROBOT.n_real, 0.3))
    component.execute(0.0)
    np.testing.assert_allclose(out(component.q_cur_out)[VEHICLE], [1500.0, -250.0, 90.0])
    with pytest.raises(ParameterError):
        component.configure({"initial_vehicle_pose": [0.0, 1.0]})


def test_target_velocities_and_accelerations_by_finite_differences() -> None:
    layout = LAYOUTS["q_arm_ref_in"]
    for period, stamps in ((0.02, 0.01), (0.0, 0.02)):  # the parameter wins over the stamps
        component = controller(period_s=period)
        dt = 0.02
        q0 = np.zeros(ROBOT.n_real)
        targets = []
        for k in range(4):
            v = np.zeros(ROBOT.n_slots)
            v[ROBOT.index("right_j2")] = 0.01 * k * k  # rad: constant acceleration 0.02/dt²
            v[VEHICLE[0]] = 0.002 * k  # m: constant speed
            targets.append(v * layout.scale_from_si)
        q_refs: list[np.ndarray] = []
        dqs: list[np.ndarray] = []
        ddqs: list[np.ndarray] = []
        for k, target in enumerate(targets):
            feed(component.q_cur_in, k * stamps, q0 if k == 0 else q_refs[-1])
            feed(component.q_arm_ref_in, k * stamps, target)
            component.execute(k * stamps)
            q_refs.append(out(component.q_ref_out))
            dqs.append(out(component.dq_ref_out))
            ddqs.append(out(component.ddq_ref_out))
        assert (dqs[0] == 0).all() and (ddqs[0] == 0).all()
        for k in range(1, 4):
            np.testing.assert_allclose(dqs[k], (q_refs[k] - q_refs[k - 1]) / dt, atol=1e-12)
            np.testing.assert_allclose(ddqs[k], (dqs[k] - dqs[k - 1]) / dt, atol=1e-9)
        j2 = ROBOT.real_index("right_j2")
        assert ddqs[3][j2] == pytest.approx(0.02 / dt**2)
        wheels = [ROBOT.real_index(f"odv_j{i}") for i in range(1, 5)]
        assert np.abs(dqs[2][wheels]).max() > 0  # the vehicle's speed shows on the wheels
        np.testing.assert_allclose(dqs[3][wheels], dqs[2][wheels], atol=1e-9)


def test_bad_input_is_ignored_and_the_last_output_kept(caplog: pytest.LogCaptureFixture) -> None:
    component = controller(period_s=0.01)
    feed(component.q_cur_in, 0.0, np.zeros(ROBOT.n_real))
    good = np.zeros(ROBOT.n_slots)
    good[ROBOT.index("left_j3")] = 10.0  # deg
    feed(component.q_arm_ref_in, 0.0, good)
    component.execute(0.0)
    q_ref, q_cur = out(component.q_ref_out), out(component.q_cur_out)
    bad_target = good.copy()
    bad_target[ROBOT.index("left_j3")] = math.nan
    bad_inputs = [
        ("q_arm_ref_in", bad_target),
        ("q_arm_ref_in", good[:-1]),
        ("q_cur_in", np.full(ROBOT.n_real, math.inf)),
        ("q_cur_in", np.zeros(ROBOT.n_real + 1)),
    ]
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        for k, (port, value) in enumerate(bad_inputs, start=1):
            feed(component.in_ports[port], 0.01 * k, value)
            component.execute(0.01 * k)
            np.testing.assert_array_equal(out(component.q_ref_out), q_ref)
            np.testing.assert_array_equal(out(component.q_cur_out), q_cur)
            for name in component.out_ports:
                assert np.isfinite(out(component.out_ports[name])).all()
    assert component.state is ComponentState.ACTIVE
    messages = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(messages) == 4
    assert "q_arm_ref_in" in messages[0] and "NaN" in messages[0]
    assert "expected 23 values, got 22" in messages[1]
    assert "q_cur_in" in messages[2]
    # and a good target afterwards is taken
    good[ROBOT.index("left_j3")] = 11.0
    feed(component.q_arm_ref_in, 0.05, good)
    component.execute(0.05)
    assert out(component.q_ref_out)[ROBOT.real_index("left_j3")] == pytest.approx(
        math.radians(11.0)
    )


def test_gripper_moves_to_its_parameter_within_its_velocity_limit() -> None:
    component = controller(period_s=0.01, gripper_deg=-30.0)
    feed(component.q_cur_in, 0.0, np.zeros(ROBOT.n_real))
    component.execute(0.0)
    assert out(component.q_ref_out)[GRIPPER] == 0.0  # holding still
    speed = min(ROBOT.joints[j].velocity for j in ROBOT.real_slots[GRIPPER].joints)
    values = []
    for k in range(1, 80):
        feed(component.q_arm_ref_in, 0.01 * k, np.zeros(ROBOT.n_slots))
        component.execute(0.01 * k)
        values.append(out(component.q_ref_out)[GRIPPER])
        assert abs(out(component.dq_ref_out)[GRIPPER]) <= speed + 1e-12
    assert values[0] == pytest.approx(-speed * 0.01)  # one period at the velocity limit
    assert values[-1] == pytest.approx(math.radians(-30.0), abs=1e-12)


def test_gripper_target_outside_the_range_is_refused() -> None:
    component = SmartPalController("c")
    component.configure({"gripper_deg": 45.0})
    with pytest.raises(ValueError, match="gripper_deg"):
        component.initialize()


def test_activation_starts_afresh() -> None:
    component = controller(period_s=0.01)
    feed(component.q_cur_in, 0.0, np.zeros(ROBOT.n_real))
    component.execute(0.0)
    component.deactivate()
    component.activate()
    writes = component.q_ref_out.write_count
    component.execute(0.01)  # no new q_cur_in since the activation: nothing written
    assert component.q_ref_out.write_count == writes
    assert component.core is not None and not component.core.started
    feed(component.q_cur_in, 0.02, np.zeros(ROBOT.n_real))
    component.execute(0.02)
    assert component.q_ref_out.write_count == writes + 1


def test_a_base_without_a_drive_is_real_slots_one_to_one() -> None:
    """TIAGo++'s robot file has no drive: its base x, y, θ are the first real slots (m, rad),
    no wheels, no odometry; the rest as on every robot."""
    tiago = load_robot("tiago_dual")
    core = ControllerCore(tiago)
    assert core.drive is None and not core.map.odometry and len(core.map.wheels) == 0
    assert [s.name for s in tiago.real_slots[:3]] == ["base_x", "base_y", "base_theta"]
    rng = np.random.default_rng(3)
    q_virtual = tiago.home_virtual() + rng.uniform(-0.2, 0.2, tiago.n_slots)
    for i in range(tiago.n_slots):
        if tiago.slots[i].kind == SlotKind.DUMMY:
            q_virtual[i] = 0.0
    q_real = core.map.real_of(q_virtual, np.zeros(tiago.n_real))
    np.testing.assert_array_equal(q_real[:3], q_virtual[:3])  # x [m], y [m], θ [rad]
    np.testing.assert_allclose(core.measure(q_real), q_virtual, atol=1e-15)
    command = core.command(q_virtual, 0.01)
    np.testing.assert_allclose(command.q, q_real, atol=1e-15)
    component = controller(robot="tiago_dual")
    assert component.core is not None and component.core.drive is None
