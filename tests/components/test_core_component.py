"""The RedundancySolutionCore component: ports, service, start-up, cycles, rejections."""

from __future__ import annotations

import logging
import math

import numpy as np
import numpy.typing as npt
import pytest

from redundancy.components.core_component import INTERFACE, RedundancySolutionCoreComponent
from redundancy.core import Mode, RedundancySolutionCore, RightLeft
from redundancy.rtc import (
    ParameterError,
    RequiredService,
    TimedDoubleSeq,
    connect_service,
    default_registry,
)

FloatArray = npt.NDArray[np.float64]


def comfortable_q(core: RedundancySolutionCore) -> FloatArray:
    """Both arms J1 = 20°, J2 = −10°, J4 = 60° (port units, degrees); the rest 0."""
    robot = core.robot
    q = np.zeros(robot.n_slots)
    for arm in ("right", "left"):
        j1, j2, _, j4, *_ = robot.arm_slots(arm)
        q[[j1, j2, j4]] = (20.0, -10.0, 60.0)
    return q


def feed(port: object, values: npt.ArrayLike, now: float) -> None:
    port.receive(TimedDoubleSeq(now, values), now, now)  # type: ignore[attr-defined]


def values(port: object) -> FloatArray:
    sample = port.last  # type: ignore[attr-defined]
    assert sample is not None, f"{port} was never written"
    return np.asarray(sample.value.data)


@pytest.fixture
def component() -> RedundancySolutionCoreComponent:
    c = RedundancySolutionCoreComponent("RedundancySolutionCore")
    c.initialize()
    c.activate()
    return c


def test_registered_with_the_ports_of_spec_section_2() -> None:
    assert default_registry.get("RedundancySolutionCore") is RedundancySolutionCoreComponent
    c = RedundancySolutionCoreComponent("core")
    assert list(c.in_ports) == ["q_cur_in", "xyzR_in", "redun_ref_in"]
    spec = ["q_ref_out", "xyzR_out", "redun_cur_out", "status_out"]
    assert list(c.out_ports) == [*spec, "state_out"]  # + the cycle's state, for observers
    service = c.provided_services["toRedundancy"]
    assert service.interface == INTERFACE == "RedundancyConfig"
    assert service.implementation is c.core
    assert all(
        p.value_type is TimedDoubleSeq for p in (*c.in_ports.values(), *c.out_ports.values())
    )


def test_period_parameter_reaches_the_core() -> None:
    c = RedundancySolutionCoreComponent("core")
    c.configure({"period_s": 0.001})
    c.initialize()
    assert c.core.period == 0.001
    c.period_s = 0.002
    c.activate()
    assert c.core.period == 0.002
    with pytest.raises(ParameterError):
        c.configure({"period_s": 0})


def test_writes_nothing_before_q_cur_in(component: RedundancySolutionCoreComponent) -> None:
    component.execute(0.0)
    assert all(p.write_count == 0 for p in component.out_ports.values())


def test_start_up_publishes_the_control_points_and_does_not_move(
    component: RedundancySolutionCoreComponent,
) -> None:
    q = comfortable_q(component.core)
    for k in range(3):
        feed(component.q_cur_in, q, 0.01 * k)
        component.execute(0.01 * k)
        np.testing.assert_allclose(values(component.q_ref_out), q, rtol=0, atol=1e-9)
    assert component.bootstrap_cycles == 3
    # xyzR_out is the forward kinematics of q_cur_in: the same as a plain core reports
    reference = RedundancySolutionCore(period=0.01)
    xyzr = values(component.xyzR_out)
    probe = reference.execute(q, xyzr)
    assert probe.xyzR_out is not None
    np.testing.assert_allclose(xyzr, probe.xyzR_out, atol=1e-9)
    assert values(component.status_out)[0] == 1.0  # every controlled quantity at its target
    assert len(values(component.redun_cur_out)) == 8
    assert component.xyzR_out.last is not None and component.xyzR_out.last.stamp == 0.02


def test_follows_the_targets_once_they_arrive(component: RedundancySolutionCoreComponent) -> None:
    q = comfortable_q(component.core)
    feed(component.q_cur_in, q, 0.0)
    component.execute(0.0)
    target = values(component.xyzR_out).copy()
    target[2] += 5.0  # right hand 5 mm up
    for k in range(1, 40):
        now = 0.01 * k
        feed(component.xyzR_in, target, now)
        component.execute(now)
        q = values(component.q_ref_out)
        feed(component.q_cur_in, q, now)  # the high-gain loop, without delay
    assert component.bootstrap_cycles == 1
    assert abs(values(component.xyzR_out)[2] - target[2]) < 1e-3
    assert values(component.status_out)[0] == 1.0
    assert component.rejected_cycles == 0


def test_the_service_port_drives_the_core(component: RedundancySolutionCoreComponent) -> None:
    consumer: RequiredService[RedundancySolutionCore] = RequiredService(
        "toRedundancy", "RedundancyConfig", "Planner"
    )
    connect_service(consumer, component.toRedundancy)
    reply = consumer.proxy.selectMode(int(Mode.REDUNDANT), int(RightLeft.LEFT), False)
    assert reply.id == 0
    assert component.core.mode == Mode.REDUNDANT
    assert component.core.type == RightLeft.LEFT


def test_rejected_inputs_keep_the_last_command_and_warn_at_a_limited_rate(
    component: RedundancySolutionCoreComponent, caplog: pytest.LogCaptureFixture
) -> None:
    q = comfortable_q(component.core)
    feed(component.q_cur_in, q, 0.0)
    component.execute(0.0)
    command = values(component.q_ref_out).copy()
    bad = values(component.xyzR_out).copy()
    bad[0] = math.nan
    with caplog.at_level(logging.WARNING, logger="redundancy.rtc"):
        for k in range(1, 251):  # 2.5 s at 10 ms: warnings at 0.01, 1.01, 2.01 s
            feed(component.q_cur_in, q, 0.01 * k)  # fresh (not stale): the core resolves
            feed(component.xyzR_in, bad, 0.01 * k)
            component.execute(0.01 * k)
    warnings = [r for r in caplog.records if "cycle rejected" in r.getMessage()]
    assert len(warnings) == 3
    assert "99 more rejected cycles" in warnings[1].getMessage()
    assert component.rejected_cycles == 250
    np.testing.assert_array_equal(values(component.q_ref_out), command)
    assert values(component.status_out)[0] == 0.0
    assert np.isfinite(values(component.xyzR_out)).all()
    assert component.state.name == "ACTIVE"


def test_a_bad_first_q_cur_in_writes_no_command(
    component: RedundancySolutionCoreComponent,
) -> None:
    feed(component.q_cur_in, np.zeros(5), 0.0)  # wrong length
    component.execute(0.0)
    assert component.q_ref_out.write_count == 0
    assert component.xyzR_out.write_count == 0
    assert values(component.status_out)[0] == 0.0
    assert component.last_output is not None and component.last_output.error is not None
