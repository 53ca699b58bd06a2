"""Service ports between processes: every RedundancyConfig operation with exact arguments, the
real core's rejections, a JSON interface, errors, time-outs and an absent provider."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

from redundancy.core import RedundancySolutionCore
from redundancy.core.types import (
    LimitValue,
    RedundantAxesMask,
    RedundantLimit,
    ReturnCode,
    ReturnID,
    RightLeft,
)
from redundancy.rtc import RequiredService, ServiceUnavailable, UnknownOperationError
from redundancy.rtc.dds import DdsTransport, MarshalError, RemoteServiceError, ServiceTimeout

from .helpers import LOADED_S, provide_main

MASK = RedundantAxesMask(left_elbow=False, lumbar_ry=False, vehicle_x=False)
LIMIT = RedundantLimit(*(LimitValue(upper=90.0 + math.pi * k, lower=-1e-9 * k) for k in range(8)))
OFFSET = [[0.0, -1.0, 0.0, 10.5], [1.0, 0.0, 0.0, -0.1], [0.0, 0.0, 1.0, 123.456789012345]]


def _consumer(transport: DdsTransport, provider: str, port: str, interface: str) -> Any:
    consumer: RequiredService[Any] = RequiredService("use", interface, "Tester")
    consumer.bind(transport.client(consumer, provider, port, interface), f"{provider}.{port}")
    return consumer


@pytest.fixture
def provider(domain: int, namespace: str, child: Callable[..., Any]) -> Iterator[None]:
    child(provide_main, domain, namespace, 0.6)
    yield


def test_every_operation_round_trips_exactly(transport: DdsTransport, provider: None) -> None:
    recorder = _consumer(transport, "Recorder", "cfg", "RedundancyConfig").proxy
    calls: list[tuple[ReturnID, tuple[Any, ...]]] = [
        (recorder.reset_original_frame(), ()),
        (recorder.select_mode(2, RightLeft.DUAL, False), (2, RightLeft.DUAL, False)),
        (recorder.selectMode(0, RightLeft.LEFT, True), (0, RightLeft.LEFT, True)),
        (recorder.select_redundancy(MASK), (MASK,)),
        (recorder.set_control_point_offset(RightLeft.RIGHT, OFFSET), (RightLeft.RIGHT, OFFSET)),
        (recorder.setControlPointOffset(1, np.array(OFFSET)), (RightLeft.LEFT, OFFSET)),
        (recorder.set_redundant_axes_limit(LIMIT), (LIMIT,)),
    ]
    for reply, expected in calls:
        # the provider answers ReturnID(0, repr(arguments as it received them)); floats' repr
        # is exact, so equal text means equal values and types
        assert reply == ReturnID(0, repr(expected))


def test_the_real_core_over_dds(transport: DdsTransport, provider: None) -> None:
    core = _consumer(transport, "Core", "toRedundancy", "RedundancyConfig").proxy
    local = RedundancySolutionCore(period=0.01)
    checks = [
        ("select_mode", (5, RightLeft.RIGHT, False)),  # rejected: BAD_MODE
        ("reset_original_frame", ()),  # rejected: no q_cur_in yet
        ("set_control_point_offset", (RightLeft.LEFT, [[math.nan] * 4] * 3)),  # rejected
        ("select_mode", (0, RightLeft.DUAL, False)),
        ("select_redundancy", (MASK,)),
        ("set_redundant_axes_limit", (local.default_limits(),)),
    ]
    for operation, args in checks:
        remote = getattr(core, operation)(*args)
        expected = getattr(local, operation)(*args)
        assert remote == expected, operation
        assert isinstance(remote, ReturnID)
    assert core.select_mode(5, RightLeft.RIGHT, False).id == 1  # ReturnCode.BAD_MODE


NAMED_MASK = {"torso_lift": True, "base_x": False, "right_elbow": True}
NAMED_LIMIT = {"torso_lift": (-1e-9, 350.0 + math.pi), "left_elbow": (-45.5, 45.25)}


def test_the_named_forms_round_trip_exactly(transport: DdsTransport, provider: None) -> None:
    """``{axis: bool}`` and ``{axis: (lower, upper)}`` (any robot's service forms) arrive as
    they were sent, in order and exactly; an empty form is still a named one."""
    recorder = _consumer(transport, "Recorder", "cfg", "RedundancyConfig").proxy
    assert recorder.select_redundancy(NAMED_MASK) == ReturnID(0, repr((NAMED_MASK,)))
    assert recorder.select_redundancy({}) == ReturnID(0, repr(({},)))
    assert recorder.set_redundant_axes_limit(NAMED_LIMIT) == ReturnID(0, repr((NAMED_LIMIT,)))
    sent = {"torso_lift": LimitValue(upper=2.5, lower=1.5)}
    assert recorder.set_redundant_axes_limit(sent) == ReturnID(
        0, repr(({"torso_lift": (1.5, 2.5)},))
    )


def test_the_named_forms_reach_a_core_on_another_robot(
    transport: DdsTransport, provider: None
) -> None:
    """TIAGo++'s core over DDS answers named calls as the same core does in-process —
    accepted ones, an unknown axis and a reversed range refused with the same ReturnID."""
    from redundancy.model import load_robot

    tiago = _consumer(transport, "Tiago", "toRedundancy", "RedundancyConfig").proxy
    local = RedundancySolutionCore(period=0.01, robot=load_robot("tiago_dual"))
    checks: list[tuple[str, Any]] = [
        ("select_redundancy", NAMED_MASK),
        ("select_redundancy", {"lumbar_ry": True}),  # SmartPal5's axis: BAD_ARGUMENT
        ("set_redundant_axes_limit", NAMED_LIMIT),
        ("set_redundant_axes_limit", {"torso_lift": (300.0, 10.0)}),  # lower > upper
        ("set_redundant_axes_limit", {"base_theta": (-90.0, 90.0)}),
    ]
    codes = []
    for operation, form in checks:
        remote = getattr(tiago, operation)(form)
        expected = getattr(local, operation)(form)
        assert remote == expected, (operation, form)
        codes.append(remote.id)
    assert codes == [
        ReturnCode.OK,
        ReturnCode.BAD_ARGUMENT,
        ReturnCode.OK,
        ReturnCode.LOWER_ABOVE_UPPER,
        ReturnCode.OK,
    ]


def test_bad_named_forms_fail_before_sending(transport: DdsTransport, provider: None) -> None:
    recorder = _consumer(transport, "Recorder", "cfg", "RedundancyConfig").proxy
    bad: list[tuple[str, Any, str]] = [
        ("select_redundancy", {"torso_lift": 1}, "boolean"),
        ("select_redundancy", {7: True}, "axis name"),
        ("select_redundancy", {f"a{k}": True for k in range(65)}, "at most 64"),
        ("set_redundant_axes_limit", {"torso_lift": (0.0, "1")}, "number"),
        ("set_redundant_axes_limit", {"torso_lift": (0.0, 1.0, 2.0)}, "lower, upper"),
        ("set_redundant_axes_limit", {"x" * 129: (0.0, 1.0)}, "axis name"),
    ]
    for operation, form, match in bad:
        with pytest.raises(MarshalError, match=match):
            getattr(recorder, operation)(form)


def test_bad_arguments_fail_before_sending(transport: DdsTransport, provider: None) -> None:
    port = _consumer(transport, "Recorder", "cfg", "RedundancyConfig")
    with pytest.raises(MarshalError, match="RightLeft"):
        port.call("selectMode", 0, 9, False)
    with pytest.raises(UnknownOperationError, match="select_mod"):
        port.call("select_mod", 0, 0, False)
    assert port.channel.calls == 0  # nothing was sent


def test_a_json_interface_and_remote_errors(transport: DdsTransport, provider: None) -> None:
    calc = _consumer(transport, "Calc", "calc", "Calculator")
    assert calc.proxy.add(0.1, 0.2) == 0.1 + 0.2
    assert calc.call("scale", [1.0, -2.5], factor=4.0) == [4.0, -10.0]
    with pytest.raises(RemoteServiceError, match="ValueError: boom") as raised:
        calc.call("fail", "boom")
    assert raised.value.error_type == "ValueError" and raised.value.remote_message == "boom"
    with pytest.raises(UnknownOperationError, match="no operation 'missing'"):
        calc.call("missing")


def test_a_slow_provider_times_out(transport: DdsTransport, provider: None) -> None:
    channel = transport.client(
        RequiredService("use", "Calculator", "Tester"), "Calc", "calc", timeout_s=0.3
    )
    assert channel.wait_for_provider(10.0)
    start = time.perf_counter()
    with pytest.raises(ServiceTimeout, match=r"no reply .* within 0\.3 s"):
        channel.call("slow", (), {})
    assert 0.3 <= time.perf_counter() - start < LOADED_S  # returns, however busy the machine
    # the late reply (when the provider is done) is discarded; the next call gets its own
    channel.timeout_s = 2.0
    assert channel.call("add", (1, 2), {}) == 3


def test_an_absent_provider_is_unavailable(transport: DdsTransport) -> None:
    channel = transport.client(
        RequiredService("use", "RedundancyConfig", "Tester"), "Nobody", "cfg", timeout_s=0.3
    )
    start = time.perf_counter()
    with pytest.raises(ServiceUnavailable, match=r"no RedundancyConfig provider Nobody\.cfg") as e:
        channel.call("selectMode", (0, RightLeft.RIGHT, False), {})
    assert not isinstance(e.value, ServiceTimeout)
    assert 0.3 <= time.perf_counter() - start < LOADED_S  # returns, however busy the machine
    assert channel.calls == 0
