"""The Planner component: ports, service calls at the phase starts, targets on the out-ports."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from textwrap import dedent
from typing import Any

import numpy as np
import pytest

import redundancy as rd
from redundancy.components.planner import Planner
from redundancy.components.ports import port_catalog
from redundancy.components.scenario import ScenarioError, load_scenario, rpy_to_matrix
from redundancy.kinematics import Kinematics
from redundancy.model.ports import final_target_to_pose
from redundancy.rtc import (
    Clock,
    Component,
    ComponentRegistry,
    ComponentState,
    System,
    SystemFileError,
    TimedDoubleSeq,
    load_system,
)

DT = 0.01
TARGET_PORTS = (
    "plan_rarm_out",
    "plan_larm_out",
    "plan_odv_out",
    "plan_relbow_out",
    "plan_lelbow_out",
    "plan_waist_out",
)

SCENARIO = """\
name: planner test
initial: {waist_ry_deg: 10, right_j1_deg: 20, right_j2_deg: -10, right_j4_deg: 60,
          left_j1_deg: 20, left_j2_deg: -10, left_j4_deg: 60}
phases:
  - name: self-motion                              # P0
    function: 4
    type: RIGHT
    duration_s: 0.5
    vehicle: {x_mm: 100, y_mm: -20, theta_deg: 5, time_s: 0.4}
    right_elbow: {elbow_deg: 10, time_s: 0.3}
  - name: arm only                                 # P1
    function: 2
    type: LEFT
    duration_s: 0.5
    redundancy: {vehicle_x: false, vehicle_y: false, waist_ry: false}
    limits: {right_elbow: {lower_deg: -90, upper_deg: 90}}
    left: {xyz_mm: [30, 20, -10], rpy_deg: [0, 0, 5], time_s: 0.4}
  - name: tool and frame                           # P2
    function: 1
    type: DUAL
    duration_s: 0.5
    offset: {type: RIGHT, xyz_mm: [0, 0, 50]}
    reset_original_frame: true
"""


@dataclass
class Journal:
    """What the fake provider saw: (trajectory time [s], operation, args)."""

    clock: Clock
    calls: list[tuple[float, str, tuple[Any, ...]]] = field(default_factory=list)
    reject: set[str] = field(default_factory=set)


class FakeRedundancy:
    """A RedundancyConfig implementation that records every call."""

    def __init__(self, journal: Journal) -> None:
        self.journal = journal

    def _record(self, operation: str, *args: Any) -> rd.ReturnID:
        self.journal.calls.append((self.journal.clock.now, operation, args))
        if operation in self.journal.reject:
            return rd.ReturnID(rd.ReturnCode.BAD_ARGUMENT, f"{operation} refused by the test")
        return rd.ReturnID(rd.ReturnCode.OK, "ok")

    def select_mode(self, mode: int, type: int, is_hold_other_arm: bool) -> rd.ReturnID:
        return self._record("select_mode", mode, type, is_hold_other_arm)

    def select_redundancy(self, redundancy: rd.RedundantAxesMask) -> rd.ReturnID:
        return self._record("select_redundancy", redundancy)

    def set_control_point_offset(self, type: int, offset: Any) -> rd.ReturnID:
        return self._record("set_control_point_offset", type, offset)

    def set_redundant_axes_limit(self, limit: rd.RedundantLimit) -> rd.ReturnID:
        return self._record("set_redundant_axes_limit", limit)

    def reset_original_frame(self) -> rd.ReturnID:
        return self._record("reset_original_frame")


class FakeCore(Component):
    """Provides ``toRedundancy`` (RedundancyConfig) with :class:`FakeRedundancy`."""

    def __init__(self, name: str, journal: Journal | None = None) -> None:
        super().__init__(name)
        self.journal = journal if journal is not None else Journal(Clock())
        self.add_provided_service("toRedundancy", "RedundancyConfig", FakeRedundancy(self.journal))


class Clockwork(Component):
    """The trajectory module's trigger: ``plan_flag_out`` = seconds since activation."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.plan_flag_out = self.add_out_port("plan_flag_out", TimedDoubleSeq)
        self.start: float | None = None
        self.offset = 0.0  # added to the clock (tests of a clock that jumps ahead) [s]

    def on_execute(self, now: float) -> None:
        self.start = now if self.start is None else self.start
        t = round(now - self.start, 9)
        self.plan_flag_out.write(TimedDoubleSeq.of(now, t + self.offset), now)


class Sink(Component):
    """Keeps every value the planner writes: port → [(now, values)]."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.ports = {p: self.add_in_port(p, TimedDoubleSeq) for p in TARGET_PORTS}
        self.seen: dict[str, list[tuple[float, tuple[float, ...]]]] = {p: [] for p in TARGET_PORTS}

    def on_execute(self, now: float) -> None:
        for name, port in self.ports.items():
            for sample in port.read_all():
                assert sample.value.tm == sample.stamp
                self.seen[name].append((now, sample.value.data))


@dataclass
class Rig:
    system: System
    planner: Planner
    journal: Journal
    sink: Sink
    clockwork: Clockwork

    def run(self, seconds: float) -> None:
        context = self.system.stepped(DT)
        context.activate()
        context.run(seconds)

    def phase_calls(self, start_s: float) -> list[str]:
        """Operations called when the trajectory's clock was first ≥ ``start_s``."""
        # the planner runs before the clockwork: it reads the previous cycle's flag
        when = start_s + DT
        return [op for t, op, _ in self.journal.calls if abs(t - when) < 1e-9]


def make_rig(tmp_path: Path, text: str = SCENARIO, reject: set[str] | None = None) -> Rig:
    path = tmp_path / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    system = System("planner-test", period_s=DT)
    journal = Journal(system.clock, reject=reject or set())
    planner = system.add(Planner("Planner"))
    planner.configure({"scenario": str(path)})
    clockwork = system.add(Clockwork("Trajectory"))
    system.add(FakeCore("Core", journal))
    sink = system.add(Sink("Sink"))
    system.connect("Trajectory.plan_flag_out", "Planner.flag_arm_in")
    for port in TARGET_PORTS:
        system.connect(f"Planner.{port}", f"Sink.{port}")
    system.connect_service("Planner.toRedundancy", "Core.toRedundancy")
    system.initialize()
    return Rig(system, planner, journal, sink, clockwork)


def initial_control_points() -> np.ndarray:
    sc = load_scenario("default")  # same initial configuration as SCENARIO
    kin = Kinematics(sc.robot)
    kin.update(sc.initial_q() * sc.robot.to_si)
    return kin.control_point.copy()


# ------------------------------------------------------------------------------ ports
def test_ports_and_service_as_spec_section_5() -> None:
    planner = Planner("Planner")
    assert list(planner.in_ports) == ["flag_arm_in"]
    assert list(planner.out_ports) == [*TARGET_PORTS, "phase_out"]  # + progress, observers
    assert all(p.value_type is TimedDoubleSeq for p in planner.out_ports.values())
    assert planner.in_ports["flag_arm_in"].value_type is TimedDoubleSeq
    service = planner.required_services["toRedundancy"]
    assert service.interface == "RedundancyConfig"
    assert Planner.parameters()["scenario"].default == "default"
    catalog = port_catalog().ports("Planner")
    assert set(catalog) == {"flag_arm_in", *TARGET_PORTS}
    lengths = {p: len(catalog[p]) for p in TARGET_PORTS}
    assert lengths == {
        "plan_rarm_out": 13,
        "plan_larm_out": 13,
        "plan_odv_out": 4,
        "plan_relbow_out": 2,
        "plan_lelbow_out": 2,
        "plan_waist_out": 4,
    }


def test_registered_as_planner() -> None:
    from redundancy.rtc import default_registry

    assert default_registry.get("Planner") is Planner


# ---------------------------------------------------------------------- service calls
def test_service_calls_in_order_at_each_phase_start(tmp_path: Path) -> None:
    rig = make_rig(tmp_path)
    rig.run(1.6)
    assert rig.phase_calls(0.0) == ["select_mode"]
    assert rig.phase_calls(0.5) == ["select_mode", "select_redundancy", "set_redundant_axes_limit"]
    assert rig.phase_calls(1.0) == [
        "select_mode",
        "select_redundancy",
        "set_control_point_offset",
        "set_redundant_axes_limit",
        "reset_original_frame",
    ]
    assert len(rig.journal.calls) == 1 + 3 + 5  # nothing between the phase starts
    args = [a for _, _, a in rig.journal.calls]
    assert args[0] == (rd.Mode.REDUNDANT, rd.RightLeft.RIGHT, False)
    assert args[1] == (rd.Mode.CP, rd.RightLeft.LEFT, False)
    assert args[2] == (rd.RedundantAxesMask(vehicle_x=False, vehicle_y=False, lumbar_ry=False),)
    (limit,) = args[3]
    defaults = rd.RedundancySolutionCore().default_limits()
    assert limit.right_elbow == rd.LimitValue(upper=90.0, lower=-90.0)
    assert limit.lumbar_ry == defaults.lumbar_ry and limit.vehicle_x == defaults.vehicle_x
    assert args[4] == (rd.Mode.CP, rd.RightLeft.DUAL, False)
    assert args[5] == (rd.RedundantAxesMask(),)  # function 1: every axis
    offset_type, hg = args[6]
    assert offset_type == rd.RightLeft.RIGHT
    np.testing.assert_allclose(hg, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 50]])
    assert args[7] == (defaults,)  # limits back to the model's
    assert args[8] == ()
    assert rig.planner.rejected == []


def test_the_real_core_accepts_every_call_of_the_default_scenario() -> None:
    core = rd.RedundancySolutionCore()
    q = load_scenario("default").initial_q()
    placeholder = np.tile(np.r_[np.zeros(3), np.eye(3).ravel()], 2)
    core.execute(q, placeholder)  # resetOriginalFrame needs a q_cur_in
    planner = Planner("Planner")
    planner.initialize()
    assert planner.plan is not None
    for phase in planner.plan.phases:
        for call in phase.calls:
            assert getattr(core, call.operation)(*call.args).ok, str(call)
            assert getattr(core, call.idl_name)(*call.args).ok, call.idl_name


def test_rejected_call_is_logged_and_kept(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    rig = make_rig(tmp_path, reject={"set_redundant_axes_limit"})
    with caplog.at_level(logging.ERROR, logger="redundancy.rtc"):
        rig.run(1.6)
    assert rig.planner.state is ComponentState.ACTIVE
    assert [(r.phase, r.call.operation) for r in rig.planner.rejected] == [
        (1, "set_redundant_axes_limit"),
        (2, "set_redundant_axes_limit"),
    ]
    assert rig.planner.rejected[0].comment == "set_redundant_axes_limit refused by the test"
    assert rig.planner.rejected[0].id == rd.ReturnCode.BAD_ARGUMENT
    errors = [r.getMessage() for r in caplog.records if r.levelno == logging.ERROR]
    assert any("setRedundantAxesLimit" in m and "rejected" in m and "arm only" in m for m in errors)
    # the phase's targets are written all the same
    assert len(rig.sink.seen["plan_larm_out"]) == 2


def test_unconnected_service_fails_at_activation() -> None:
    planner = Planner("Planner")
    planner.initialize()
    planner.activate()
    assert planner.state is ComponentState.ERROR
    assert planner.last_error is not None
    assert "toRedundancy (RedundancyConfig) is not connected" in planner.last_error.message


# ---------------------------------------------------------------------------- targets
def test_targets_written_once_per_phase_with_layout_and_units(tmp_path: Path) -> None:
    rig = make_rig(tmp_path)
    rig.run(1.6)
    seen = rig.sink.seen
    counts = {port: len(values) for port, values in seen.items()}
    assert counts == {
        "plan_rarm_out": 1,  # phase 2
        "plan_larm_out": 2,  # phases 1 and 2
        "plan_odv_out": 1,  # phase 0 (mode 1: the redundant axes of RIGHT)
        "plan_relbow_out": 1,
        "plan_lelbow_out": 0,
        "plan_waist_out": 1,
    }
    for port in TARGET_PORTS:
        assert all(len(v) == len(port_catalog().layout("Planner", port)) for _, v in seen[port])
    # phase 0: vehicle x, y [mm], θ [deg], time [s]; elbow ψ [deg], time; waist rx, ry, rz, time
    ((t0, odv),) = seen["plan_odv_out"]
    assert t0 == pytest.approx(DT) and odv == (100.0, -20.0, 5.0, 0.4)
    kin = Kinematics(rd.load_robot())
    kin.update(load_scenario("default").initial_q() * kin.robot.to_si)
    ((_, relbow),) = seen["plan_relbow_out"]
    assert relbow == pytest.approx((np.degrees(kin.swivel[0]) + 10.0, 0.3))
    ((_, waist),) = seen["plan_waist_out"]
    assert waist == (0.0, 10.0, 0.0, 0.4)  # rx, rz are dummies; implied time: the longest
    # phase 1: the left hand 30 mm forward, 20 mm left, 10 mm down (O axes), turned 5° about z
    layout = port_catalog().layout("Planner", "plan_larm_out")
    (t1, larm1), (t2, _) = seen["plan_larm_out"]
    assert t1 == pytest.approx(0.5 + DT)
    T, time_s = final_target_to_pose(layout, larm1)
    cp = initial_control_points()
    np.testing.assert_allclose(larm1[:3], cp[1][:3, 3] * 1e3 + [30, 20, -10], atol=1e-9)
    np.testing.assert_allclose(T[:3, :3], rpy_to_matrix([0, 0, 5]) @ cp[1][:3, :3], atol=1e-12)
    np.testing.assert_allclose(np.reshape(larm1[3:12], (3, 3)), T[:3, :3])  # row-major
    assert time_s == 0.4
    # phase 2 (offset and resetOriginalFrame): written one cycle after the calls; the right
    # control point is the tool point 50 mm along the hand, in the new O (the vehicle frame at
    # its previous target)
    assert t2 == pytest.approx(1.0 + 2 * DT)
    ((t_r, rarm),) = seen["plan_rarm_out"]
    assert t_r == pytest.approx(1.0 + 2 * DT)
    tool = cp[0].copy()
    tool[:3, 3] += 0.05 * tool[:3, 2]
    c, s = np.cos(np.radians(5.0)), np.sin(np.radians(5.0))
    vehicle = np.array([[c, -s, 0, 0.1], [s, c, 0, -0.02], [0, 0, 1, 0], [0, 0, 0, 1]])
    expected = np.linalg.inv(vehicle) @ tool
    T_r, t_interp = final_target_to_pose(port_catalog().layout("Planner", "plan_rarm_out"), rarm)
    np.testing.assert_allclose(T_r, expected, atol=1e-12)
    assert t_interp == 0.25  # implied: half the phase (it gives no target of its own)


def test_phase_attribute_and_finished(tmp_path: Path) -> None:
    rig = make_rig(tmp_path)
    context = rig.system.stepped(DT)
    context.activate()
    assert rig.planner.phase is None and rig.planner.phase_index == -1
    context.step()  # no flag yet: the planner runs before the trajectory
    assert rig.planner.phase is None
    context.step()
    phase = rig.planner.phase
    assert phase is not None
    assert (phase.index, phase.name, phase.function, phase.type, phase.mode, phase.start_s) == (
        0,
        "self-motion",
        4,
        rd.RightLeft.RIGHT,
        rd.Mode.REDUNDANT,
        0.0,
    )
    context.run(0.5)
    phase = rig.planner.phase
    assert rig.planner.phase_index == 1 and phase is not None and phase.name == "arm only"
    assert not rig.planner.finished
    context.run(1.0)
    assert rig.planner.phase_index == 2 and rig.planner.finished
    assert [r.scenario_s for r in rig.planner.records] == pytest.approx([0.0, 0.5, 1.0])
    assert rig.planner.records[2].targets_now == pytest.approx(rig.planner.records[2].now + DT)


def test_phases_due_together_start_in_order(tmp_path: Path) -> None:
    rig = make_rig(tmp_path)
    rig.clockwork.offset = 5.0  # the first flag already says 5 s
    context = rig.system.stepped(DT)
    context.activate()
    context.run(3 * DT)
    ops = [op for _, op, _ in rig.journal.calls]
    assert ops[:4] == [
        "select_mode",
        "select_mode",
        "select_redundancy",
        "set_redundant_axes_limit",
    ]
    assert [r.phase.index for r in rig.planner.records] == [0, 1, 2]
    assert len(rig.sink.seen["plan_larm_out"]) == 2  # phase 1's and phase 2's (delayed) targets


def test_bad_flag_is_ignored(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    rig = make_rig(tmp_path)
    port = rig.planner.flag_arm_in
    rig.planner.activate()
    port.receive(TimedDoubleSeq.of(0.0, float("nan")), 0.0, 0.0)
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        rig.planner.execute(0.0)
    assert rig.planner.records == [] and rig.journal.calls == []
    assert any("ignoring flag_arm_in" in r.getMessage() for r in caplog.records)
    port.receive(TimedDoubleSeq.of(0.0, 0.0, 1.0), 0.0, 0.0)  # two values: wrong length
    rig.planner.execute(0.01)
    assert rig.planner.records == []
    port.receive(TimedDoubleSeq.of(0.02, 0.0), 0.02, 0.02)
    rig.planner.execute(0.02)
    assert rig.planner.phase_index == 0


def test_reactivation_replays_and_reloads_a_changed_scenario(tmp_path: Path) -> None:
    rig = make_rig(tmp_path)
    rig.run(0.2)
    rig.planner.deactivate()
    rig.planner.configure({"scenario": "short"})
    rig.planner.activate()
    assert rig.planner.plan is not None and rig.planner.plan.scenario.name == "short"
    assert rig.planner.records == [] and rig.planner.scenario_time_s is None


# ------------------------------------------------------------------------- system file
def test_bad_scenario_stops_the_system_file_with_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "phases:\n  - {name: a, function: 3, type: DUAL, duration_s: 1}\n", encoding="utf-8"
    )
    system_file = tmp_path / "system.yaml"
    system_file.write_text(
        dedent(
            f"""\
            components:
              - name: Planner
                type: Planner
                config: {{scenario: {bad}}}
              - name: Core
                type: FakeCore
            service_connections:
              - consumer: Planner.toRedundancy
                provider: Core.toRedundancy
            """
        ),
        encoding="utf-8",
    )
    registry = ComponentRegistry()
    registry.register(Planner, "Planner")
    registry.register(FakeCore)
    with pytest.raises(SystemFileError) as caught:
        load_system(system_file, registry)
    message = str(caught.value)
    assert message.startswith(f"{system_file}:2:")
    assert f"{bad}:2:" in message and "expected type RIGHT or LEFT, not DUAL" in message


def test_load_scenario_error_is_a_value_error() -> None:
    assert issubclass(ScenarioError, ValueError)


def test_a_restarted_trajectory_clock_continues_the_scenario(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    rig = make_rig(tmp_path)
    rig.run(0.7)  # phases 0 (at 0 s) and 1 (at 0.5 s) have started
    assert rig.planner.phase_index == 1
    rig.clockwork.start = None  # the trajectory module restarts: its clock counts from 0
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        rig.run(0.5)
    assert rig.planner.clock_restarts == 1
    assert any("clock went back" in r.getMessage() for r in caplog.records)
    # neither replayed nor delayed: phase 2 (at 1.0 s) starts 0.3 s of scenario later, plus
    # the cycle of the restart (its clock value 0 stands for the time already reached)
    starts = [t for t, op, _ in rig.journal.calls if op == "select_mode"]
    assert len(starts) == 3
    assert starts[2] == pytest.approx(1.0 + 2 * DT, abs=1e-9)
    assert rig.planner.scenario_time_s == pytest.approx(1.2 - 3 * DT, abs=1e-9)
