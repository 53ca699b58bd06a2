"""The Simulator component: ports, holding still, high-gain imposition, wheel odometry,
initial configuration, bad input, dynamic mode, step hooks."""

from __future__ import annotations

import math
import os

import numpy as np
import numpy.typing as npt
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco
pytest.importorskip("mujoco", reason="mujoco==4.0.1 is not installed")

from redundancy.components.controller_model import Odometry
from redundancy.components.simulator import SimulatorComponent
from redundancy.kinematics.omni_drive import OmniDrive
from redundancy.rtc import ParameterError, TimedDoubleSeq, default_registry
from redundancy.sim import sim_joints

N_REAL = sim_joints().n_real

FloatArray = npt.NDArray[np.float64]
PERIOD = 0.01


def make(**config: object) -> SimulatorComponent:
    sim = SimulatorComponent("Simulator")
    sim.configure({"period_s": PERIOD, **config})
    sim.initialize()
    return sim


def feed(port: object, values: npt.ArrayLike, now: float) -> None:
    port.receive(TimedDoubleSeq(now, values), now, now)  # type: ignore[attr-defined]


def q_cur(sim: SimulatorComponent) -> FloatArray:
    sample = sim.q_cur_out.last
    assert sample is not None
    return np.asarray(sample.value.data)


def some_q(sim: SimulatorComponent) -> FloatArray:
    """A configuration inside the joint ranges (wheels and all)."""
    lower, upper = sim.engine.joint_limits
    lower = np.where(np.isfinite(lower), lower, -2.0)
    upper = np.where(np.isfinite(upper), upper, 2.0)
    return np.asarray(lower + 0.3 * (upper - lower))


def test_registered_with_the_ports_of_spec_section_5() -> None:
    assert default_registry.get("Simulator") is SimulatorComponent
    sim = SimulatorComponent("sim")
    assert list(sim.in_ports) == ["q_ref_in", "dq_ref_in", "ddq_ref_in"]
    assert list(sim.out_ports) == ["q_cur_out", "vehicle_out"]  # + the pose, for observers


def test_parameters_are_checked() -> None:
    sim = SimulatorComponent("sim")
    for bad in ({"mode": "fast"}, {"period_s": -1.0}, {"initial_q": [0.0] * 5}):
        with pytest.raises(ParameterError):
            sim.configure(bad)
    with pytest.raises(ParameterError):
        sim.configure({"initial_vehicle_pose": [0.0, math.nan, 0.0]})


@pytest.mark.parametrize(
    ("period", "timestep"), [(0.01, 0.001), (0.0005, 0.0005), (0.0025, 0.0025 / 3)]
)
def test_automatic_timestep_divides_the_period(period: float, timestep: float) -> None:
    sim = SimulatorComponent("sim")
    sim.configure({"period_s": period})
    sim.initialize()
    assert sim.engine.timestep == pytest.approx(timestep)


def test_holds_the_initial_configuration_before_any_reference() -> None:
    sim = make()
    q0 = some_q(sim)
    sim.set_initial_state(q0, (0.5, -0.2, 0.3))
    sim.activate()
    for k in range(5):
        sim.execute(k * PERIOD)
        np.testing.assert_allclose(q_cur(sim), q0, atol=1e-12)
    assert sim.engine.vehicle_pose() == pytest.approx((0.5, -0.2, 0.3))
    assert sim.engine.time == pytest.approx(5 * PERIOD)
    assert sim.q_cur_out.last is not None and sim.q_cur_out.last.stamp == 4 * PERIOD


def test_high_gain_imposes_q_ref_in_exactly() -> None:
    sim = make()
    sim.activate()
    q = some_q(sim)
    feed(sim.q_ref_in, q, 0.0)
    sim.execute(0.0)
    np.testing.assert_array_equal(q_cur(sim), q)
    sim.execute(PERIOD)  # nothing new: the reference is held
    np.testing.assert_array_equal(q_cur(sim), q)


def test_vehicle_pose_is_the_odometry_of_the_commanded_wheels() -> None:
    sim = make()
    sim.set_initial_state(np.zeros(N_REAL), (0.1, 0.2, 0.0))
    sim.activate()
    drive = OmniDrive.from_robot(sim.description)
    wheels = [sim.description.real_index(f"odv_j{i}") for i in range(1, 5)]
    odometry = Odometry(drive, (0.1, 0.2, 0.0), np.zeros(4))  # what the controller integrates
    q = np.zeros(N_REAL)
    pose = np.array([0.1, 0.2, 0.0])
    for k in range(1, 51):  # an arc: forward, leftward and turning
        target = pose + np.array([0.004, 0.001, 0.01])
        q[wheels] += drive.wheel_increments(pose, target)
        pose = target
        feed(sim.q_ref_in, q, k * PERIOD)
        sim.execute(k * PERIOD)
        np.testing.assert_allclose(odometry.update(q_cur(sim)[wheels]), sim.engine.vehicle_pose())
    np.testing.assert_allclose(sim.engine.vehicle_pose(), pose, atol=1e-12)
    np.testing.assert_allclose(sim.vehicle_pose, pose, atol=1e-12)


def test_bad_references_are_not_applied() -> None:
    sim = make()
    sim.activate()
    q = some_q(sim)
    feed(sim.q_ref_in, q, 0.0)
    sim.execute(0.0)
    bad = q.copy()
    bad[3] = math.nan
    for k, value in enumerate((bad, q[:5]), start=1):
        feed(sim.q_ref_in, value, k * PERIOD)
        sim.execute(k * PERIOD)
        np.testing.assert_array_equal(q_cur(sim), q)
    assert sim.rejected_cycles == 2
    assert sim.state.name == "ACTIVE"


def test_dynamic_mode_follows_a_slow_reference() -> None:
    sim = make(mode="dynamic")
    sim.activate()
    assert sim.engine.mode == "dynamic"
    start = np.zeros(N_REAL)
    goal = 0.3 * some_q(sim)
    for k in range(1, 101):
        s = 0.5 - 0.5 * math.cos(math.pi * min(1.0, k / 60))
        feed(sim.q_ref_in, start + s * (goal - start), k * PERIOD)
        sim.execute(k * PERIOD)
    np.testing.assert_allclose(q_cur(sim), goal, atol=2e-3)


def test_step_hooks_run_after_every_step() -> None:
    sim = make()
    sim.activate()
    seen: list[float] = []
    sim.add_step_hook(seen.append)
    for k in range(3):
        sim.execute(k * PERIOD)
    sim.remove_step_hook(seen.append)
    sim.execute(3 * PERIOD)
    assert seen == [0.0, PERIOD, 2 * PERIOD]


def test_dynamic_vehicle_stops_where_the_wheels_put_it() -> None:
    sim = make(mode="dynamic")
    sim.activate()
    drive = OmniDrive.from_robot(sim.description)
    wheels = [sim.description.real_index(f"odv_j{i}") for i in range(1, 5)]
    q = np.zeros(N_REAL)
    pose = np.zeros(3)
    for k in range(1, 151):  # 0.5 s forward and turning at constant speed, an abrupt stop
        target = np.array([0.05, 0.0, 0.1]) * min(1.0, k / 50)
        q[wheels] += drive.wheel_increments(pose, target)
        pose = target
        feed(sim.q_ref_in, q, k * PERIOD)
        feed(sim.dq_ref_in, np.zeros(N_REAL), k * PERIOD)
        feed(sim.ddq_ref_in, np.zeros(N_REAL), k * PERIOD)
        sim.execute(k * PERIOD)
    np.testing.assert_allclose(sim.engine.vehicle_pose(), pose, atol=1e-4)
    before = np.array(sim.engine.vehicle_pose())
    for k in range(151, 161):
        sim.execute(k * PERIOD)
    np.testing.assert_allclose(sim.engine.vehicle_pose(), before, atol=1e-6)  # at rest
