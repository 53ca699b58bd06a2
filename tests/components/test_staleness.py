"""Staleness (issue 5): inputs older than ``max_age_s`` are treated as missing. The core keeps
its last command and says so; the controller and the simulator hold; each episode is logged
once; fresh values end it."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

from redundancy.components.controller import SmartPalController
from redundancy.components.core_component import (
    STALE_BITS,
    RedundancySolutionCoreComponent,
)
from redundancy.components.simulator import SimulatorComponent
from redundancy.components.staleness import DEFAULT_MAX_AGE_S, StaleWatch
from redundancy.core import Mode, RightLeft
from redundancy.rtc import InPort, ParameterError, TimedDoubleSeq

from .test_core_component import comfortable_q, feed, values

DT = 0.01


# ------------------------------------------------------------------------------ StaleWatch
def test_a_watch_logs_each_episode_once(caplog: pytest.LogCaptureFixture) -> None:
    port: InPort[TimedDoubleSeq] = InPort("x_in", TimedDoubleSeq, "C")
    watch = StaleWatch((port,), logging.getLogger("redundancy.rtc.C"), "holding")
    assert watch.stale(5.0, 0.05) == ()  # never had a value: not stale
    feed(port, [1.0], 0.0)
    with caplog.at_level(logging.INFO, logger="redundancy.rtc"):
        assert watch.stale(0.05, 0.05) == ()  # exactly the bound: still fresh
        for k in range(6, 20):
            assert watch.stale(0.01 * k, 0.05) == (port,)
        feed(port, [2.0], 0.2)
        assert watch.stale(0.2, 0.05) == ()
    assert (watch.cycles, watch.episodes, watch.since) == (14, 1, None)
    messages = [r.getMessage() for r in caplog.records]
    assert len(messages) == 2
    assert "stale input: x_in (0.060 s old)" in messages[0] and "holding" in messages[0]
    assert "fresh again after 0.140 s (14 stale cycles)" in messages[1]
    assert caplog.records[0].levelno == logging.WARNING


# ------------------------------------------------------------------------------ the core
@pytest.fixture
def core() -> RedundancySolutionCoreComponent:
    c = RedundancySolutionCoreComponent("RedundancySolutionCore")
    c.initialize()
    c.activate()
    return c


def moving_core(core: RedundancySolutionCoreComponent, cycles: int) -> tuple[np.ndarray, float]:
    """The high-gain loop following a target that rises 1 mm per cycle; the time of the last
    cycle [s]."""
    q = comfortable_q(core.core)
    feed(core.q_cur_in, q, 0.0)
    core.execute(0.0)
    target = values(core.xyzR_out).copy()
    now = 0.0
    for k in range(1, cycles + 1):
        now = DT * k
        target[2] += 1.0
        feed(core.xyzR_in, target, now)
        feed(core.q_cur_in, q, now)
        core.execute(now)
        q = values(core.q_ref_out).copy()
    return target, now


def test_the_core_keeps_its_last_command_while_the_references_are_stale(
    core: RedundancySolutionCoreComponent, caplog: pytest.LogCaptureFixture
) -> None:
    assert core.max_age_s == DEFAULT_MAX_AGE_S
    target, now = moving_core(core, 10)
    header = core.state_layout.header
    held: np.ndarray | None = None
    expected_stale = 0
    with caplog.at_level(logging.INFO, logger="redundancy.rtc"):
        for k in range(1, 31):  # the trajectory is gone; the measurement keeps coming
            t = now + DT * k
            before = values(core.q_ref_out).copy()
            before_xyzr = values(core.xyzR_out).copy()
            feed(core.q_cur_in, before, t)  # the high-gain loop goes on
            written = core.q_ref_out.write_count
            core.execute(t)
            assert core.q_ref_out.write_count == written + 1  # written every cycle
            state = values(core.state_out)
            if t - now > DEFAULT_MAX_AGE_S:  # the age the core computes
                expected_stale += 1
                held = before if held is None else held
                np.testing.assert_array_equal(values(core.q_ref_out), held)  # the last command
                np.testing.assert_array_equal(values(core.xyzR_out), before_xyzr)
                assert values(core.status_out)[0] == 0.0
                assert state[header["stale"]] == STALE_BITS["xyzR_in"]
                assert state[header["converged"]] == 0.0
            else:
                assert state[header["stale"]] == 0.0
        assert held is not None
        assert core.staleness.episodes == 1
        assert core.staleness.cycles == expected_stale >= 25
        # the trajectory is back: resolution resumes at once
        t = now + DT * 31
        feed(core.xyzR_in, target + np.r_[0, 0, 1.0, np.zeros(21)], t)
        feed(core.q_cur_in, held, t)
        core.execute(t)
    assert values(core.state_out)[header["stale"]] == 0.0
    assert not np.array_equal(values(core.q_ref_out), held)  # moving towards the new target
    stale_logs = [r for r in caplog.records if "stale input" in r.getMessage()]
    fresh_logs = [r for r in caplog.records if "fresh again" in r.getMessage()]
    assert len(stale_logs) == 1 and len(fresh_logs) == 1
    assert "xyzR_in" in stale_logs[0].getMessage()
    assert "keeping the last command" in stale_logs[0].getMessage()


def test_the_core_holds_when_the_measurement_is_stale(
    core: RedundancySolutionCoreComponent,
) -> None:
    target, now = moving_core(core, 5)
    header = core.state_layout.header
    held: np.ndarray | None = None
    for k in range(1, 11):  # the controller is gone; the references keep coming
        t = now + DT * k
        before = values(core.q_ref_out).copy()
        target[2] += 1.0
        feed(core.xyzR_in, target, t)
        core.execute(t)
        if t - now > DEFAULT_MAX_AGE_S:
            held = before if held is None else held
            np.testing.assert_array_equal(values(core.q_ref_out), held)
            assert values(core.state_out)[header["stale"]] == STALE_BITS["q_cur_in"]
            assert values(core.status_out)[0] == 0.0
    assert held is not None and core.staleness.episodes == 1


def test_max_age_s_must_be_positive() -> None:
    c = RedundancySolutionCoreComponent("RedundancySolutionCore")
    for bad in (0.0, -1.0, "soon", True):
        with pytest.raises(ParameterError):
            c.configure({"max_age_s": bad})
    c.configure({"max_age_s": float("inf")})  # never stale
    assert c.max_age_s == float("inf")


# ------------------------------------------------------------------------------ the controller
def test_the_controller_holds_the_measured_joints_when_its_target_is_stale(
    caplog: pytest.LogCaptureFixture,
) -> None:
    controller = SmartPalController("SmartPal_controller")
    controller.initialize()
    controller.activate()
    n_virtual = controller.description.n_slots
    measured_real = np.zeros(controller.description.n_real)
    target = np.zeros(n_virtual)
    for k in range(5):
        t = DT * k
        target[0] = 10.0 * k  # vehicle x [mm], moving
        feed(controller.q_cur_in, measured_real, t)
        feed(controller.q_arm_ref_in, target, t)
        controller.execute(t)
    assert values(controller.q_ref_out).any()  # commanding the target
    last = DT * 4
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        for k in range(5, 20):  # the core is gone
            t = DT * k
            feed(controller.q_cur_in, measured_real, t)
            controller.execute(t)
    # the command is the measured (real) joints, latched when the target went stale
    np.testing.assert_allclose(values(controller.q_ref_out), measured_real, atol=1e-12)
    np.testing.assert_allclose(values(controller.dq_ref_out), 0.0, atol=1e-9)
    assert controller.target_staleness.episodes == 1
    assert controller.target_staleness.cycles == sum(
        1 for k in range(5, 20) if DT * k - last > DEFAULT_MAX_AGE_S + 1e-9
    )
    assert sum("holding the current joints" in r.getMessage() for r in caplog.records) == 1


def test_the_controller_stops_reporting_a_stale_measurement() -> None:
    controller = SmartPalController("SmartPal_controller")
    controller.initialize()
    controller.activate()
    real = np.zeros(controller.description.n_real)
    feed(controller.q_cur_in, real, 0.0)
    controller.execute(0.0)
    assert controller.q_cur_out.write_count == 1
    for k in range(1, 10):  # the simulator is gone
        controller.execute(DT * k)
    # written while the measurement was younger than max_age_s, not after
    assert controller.q_cur_out.write_count == 1 + 5
    assert controller.measurement_staleness.episodes == 1


# ------------------------------------------------------------------------------ the simulator
def test_the_simulator_holds_its_last_reference_while_it_is_stale() -> None:
    sim = SimulatorComponent("Simulator")
    sim.configure({"period_s": DT})
    sim.initialize()
    sim.activate()
    lower, upper = sim.engine.joint_limits
    lower = np.where(np.isfinite(lower), lower, -2.0)
    upper = np.where(np.isfinite(upper), upper, 2.0)
    q = lower + 0.3 * (upper - lower)
    feed(sim.q_ref_in, q, 0.0)
    feed(sim.dq_ref_in, np.full(len(q), 0.1), 0.0)
    sim.execute(0.0)
    held = values(sim.q_cur_out).copy()
    for k in range(1, 20):  # the controller is gone
        sim.execute(DT * k)
        np.testing.assert_allclose(values(sim.q_cur_out), held, atol=1e-9)
    assert sim.staleness.episodes == 1
    assert sim.staleness.cycles == 14


# ------------------------------------------------------------------------------ restart
def test_a_restarted_core_continues_the_saved_service_state(tmp_path: Path) -> None:
    path = tmp_path / "core.state.json"
    first = RedundancySolutionCoreComponent("RedundancySolutionCore")
    first.configure({"state_file": str(path)})
    first.initialize()
    first.activate()
    assert not path.exists()  # nothing accepted yet
    assert first.core.select_mode(1, 0, False).id == 0
    assert first.core.select_mode(9, 0, False).id != 0  # refused: not saved
    saved = json.loads(path.read_text())
    assert (saved["mode"], saved["type"], saved["config_calls"]) == (1, 0, 1)
    second = RedundancySolutionCoreComponent("RedundancySolutionCore")
    second.configure({"state_file": str(path)})
    second.initialize()
    assert (second.core.mode, second.core.type) == (Mode.REDUNDANT, RightLeft.RIGHT)
    assert second.core.config_calls == 1  # observers keep counting from there
    path.write_text("{not json")
    third = RedundancySolutionCoreComponent("RedundancySolutionCore")
    third.configure({"state_file": str(path)})
    third.initialize()  # a broken file: the defaults, with a warning
    assert (third.core.mode, third.core.config_calls) == (Mode.CP, 0)
