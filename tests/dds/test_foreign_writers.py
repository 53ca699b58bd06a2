"""Foreign writers: a plain ``cyclonedds`` participant in another process writes to every
in-port of every component of the sample system — wrong lengths, NaN, values beyond their
plausible range, a shortening ``data_offset``, a 100 kB layout label, 10⁶ numbers, malformed
CDR, floods at up to 10 kHz — and sends malformed ``RedundancyConfig`` requests to the core.
The component under test runs in this process on its own ``DdsTransport``, stepped in real time
in a thread as ``redundancy component`` steps it; the writer is :mod:`.foreign`.

Asserted: every bad sample is refused (counted per port, one warning per episode), the port
keeps its last good value, the component keeps its period while it is flooded
(:meth:`Period.kept`: at least half of its nominal steps, or at most half a CPU used on a
machine too loaded for that) and stays ACTIVE; a malformed request gets an error reply and
the core serves on.
"""

from __future__ import annotations

import logging
import math
import struct
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import pytest

from redundancy.apps.component import SYSTEM_FILE
from redundancy.components.core_component import RedundancySolutionCoreComponent
from redundancy.components.ports import port_catalog
from redundancy.model.ports import PortLayout
from redundancy.rtc import Clock, Component, ComponentState, InPort, read_system_file
from redundancy.rtc.dds import DdsConnector, DdsOptions, DdsTransport, build_node, execution_context
from redundancy.rtc.dds.services import CallStatus
from redundancy.rtc.execution import RealTimeExecutionContext
from tests.waiting import wait_until

from . import foreign
from .conftest import SPAWN
from .helpers import LINGER_S, LOADED_S

FLOOD_HZ = 10_000.0
FLOOD_SAMPLES = 4_000
"""A flood of 0.4 s at 10 kHz (longer when the writer gets less CPU)."""
HUGE = 1_000_000
COMPONENTS = [
    "Simulator",
    "SmartPalController",
    "Planner",
    "TrajectoryCalculation",
    "RedundancySolutionCore",
]


class Writer:
    """The foreign writer process (:func:`.foreign.writer_main`), driven over a pipe."""

    def __init__(self, domain: int) -> None:
        self.conn, child_conn = SPAWN.Pipe()
        self.ready, self.stop = SPAWN.Event(), SPAWN.Event()
        self.process = SPAWN.Process(
            target=foreign.writer_main,
            args=(domain, child_conn, self.ready, self.stop),
            daemon=True,
        )
        self.process.start()
        if not self.ready.wait(30.0):
            raise AssertionError("the foreign writer was not ready within 30 s")

    def __call__(self, *command: Any) -> Any:
        self.conn.send(command)
        if not self.conn.poll(LINGER_S):
            raise AssertionError(f"the foreign writer did not answer {command[:2]}")
        answer = self.conn.recv()
        assert answer[0] != "error", answer
        return answer

    def close(self) -> None:
        self.stop.set()
        self.process.join(5.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(2.0)


@pytest.fixture(scope="module")
def writer(domain: int) -> Iterator[Writer]:
    process = Writer(domain)
    yield process
    process.close()


class CycleCpu:
    """A step listener: the CPU time of the execution thread per cycle (its sleep, in which
    the transport serves and polls, and its step) — what a cycle costs, however loaded the
    machine."""

    def __init__(self) -> None:
        self.cycles: list[float] = []
        self._last: float | None = None

    def __call__(self, now: float) -> None:
        cpu = time.thread_time()
        if self._last is not None:
            self.cycles.append(cpu - self._last)
        self._last = cpu


@dataclass
class Node:
    """A component of the sample system alone in this process, running in real time."""

    component: Component
    transport: DdsTransport
    context: RealTimeExecutionContext
    period_s: float
    cycle_cpu: CycleCpu
    thread: threading.Thread
    """The execution thread: alive as long as the component runs."""


@pytest.fixture
def node(request: pytest.FixtureRequest, domain: int, namespace: str) -> Iterator[Node]:
    name: str = request.param
    options = DdsOptions(namespace=namespace, domain_id=domain)
    transport = DdsTransport(Clock(), options, local={name})
    thread: threading.Thread | None = None
    context: RealTimeExecutionContext | None = None
    try:
        system = build_node(read_system_file(SYSTEM_FILE), name, transport)
        component = system.component(name)
        component.activate()
        made = execution_context(system, "realtime")
        assert isinstance(made, RealTimeExecutionContext)
        context = made
        cycle_cpu = CycleCpu()
        context.add_step_listener(cycle_cpu)
        thread = threading.Thread(target=context.run, args=(60.0,), daemon=True)
        thread.start()
        yield Node(component, transport, context, system.period_s, cycle_cpu, thread)
    finally:
        if context is not None:
            context.stop()
        transport.wake()
        if thread is not None:
            thread.join(LOADED_S)
        transport.close()


def wait_for(condition: Callable[[], bool], what: str) -> None:
    wait_until(condition, LOADED_S, what, poll_s=0.002)


def good_value(layout: PortLayout) -> list[float]:
    """A valid value: zeros, identity rotations, interpolation times of 1 s, and −1.25 in the
    first field (a planner's clock before its first phase)."""
    values = [0.0] * len(layout)
    for rows in layout.rotation_index:
        for k, i in enumerate(rows):
            values[int(i)] = 1.0 if k in (0, 4, 8) else 0.0
    for i, name in enumerate(layout.fields):
        if name == "time":
            values[i] = 1.0
    values[0] = -1.25
    return values


def topic_of(port: InPort[Any]) -> str:
    connector = port.connector
    assert isinstance(connector, DdsConnector), port
    return connector.topic


def refusal_warnings(caplog: pytest.LogCaptureFixture, port: InPort[Any]) -> int:
    text = f"{port.full_name} refuses a sample"
    return sum(1 for r in caplog.records if r.levelno == logging.WARNING and text in r.getMessage())


MALFORMED = b"\x00\x01\x00\x00" + struct.pack("<III", 0, 0, 2**31) + b"\x7f" * 16
"""CDR of a ``Float64MultiArray`` that claims 2³¹ numbers and holds 16 bytes."""


class Period:
    """The steps of a component, the CPU time of its cycles and of its process over a
    wall-clock window."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.steps, self.cycles = node.context.steps, len(node.cycle_cpu.cycles)
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def kept(self) -> tuple[bool, str]:
        """Whether the component kept its period over the window, and a description:

        * no cycle took more than three periods of CPU time (whatever the load, cycles fit
          in the period but for a rare overrun — a garbage collection; a 10⁶-element sample
          decoded in a cycle costs 13 periods here), and
        * at least half of the nominal steps ran — or, on a machine too loaded for that, the
          process (the component, its transport, Cyclone's threads) used at most half a CPU
          meanwhile: the flood did not take its time.
        """
        wall = time.perf_counter() - self.wall
        cpu = time.process_time() - self.cpu
        done = self.node.context.steps - self.steps
        nominal = wall / self.node.period_s
        cycles = self.node.cycle_cpu.cycles[self.cycles :]
        worst = max(cycles, default=0.0)
        text = (
            f"{done} of {nominal:.0f} nominal steps in {wall:.3f} s, {cpu / wall:.2f} CPU, the "
            f"costliest cycle {worst * 1e3:.1f} ms of CPU"
        )
        fits = worst <= 3.0 * self.node.period_s
        running = done > 0 and self.node.thread.is_alive()
        return running and fits and (done >= 0.5 * nominal or cpu <= 0.5 * wall), text


def keeps_its_period(node: Node, port: InPort[Any], writer: Writer, command: Any) -> None:
    """The component keeps its period (:meth:`Period.kept`) while ``command`` is written."""
    period = Period(node)
    _, sent, seconds = writer(*command)
    kept, text = period.kept()
    assert sent == command[3]
    assert kept, f"{port.full_name}, {sent} samples at {sent / seconds:.0f} Hz: {text}"


def attack(node: Node, writer: Writer, port: InPort[Any], layout: PortLayout, caplog: Any) -> None:
    """Every kind of bad sample on ``port``'s topic; the port refuses each and keeps ``good``."""
    topic = topic_of(port)
    good = good_value(layout)
    writer("data", topic, good, 1, 0.0)
    wait_for(lambda: port.latest is not None and list(port.latest.value.data) == good, "good")
    nan = list(good)
    nan[len(nan) // 2] = math.nan
    refused = port.refused
    for kind, *payload in [
        ("data", good[:-1], 1, 0.0),  # one value short
        ("data", [*good, 0.0], 1, 0.0),  # one value too many
        ("data", nan, 1, 0.0),
        ("data", [1e300] * len(good), 1, 0.0),  # finite, beyond every plausible range
        ("layout", good, 1, ""),  # data_offset 1: the data starts one value late
        ("layout", good, 0, "x" * 100_000),  # a label of 100 kB: refused by its size
        ("big", HUGE, 1),
    ]:
        writer(kind, topic, *payload)
        refused += 1
        wait_for(lambda n=refused: port.refused == n, f"{port.full_name} refuses a {kind}")
        assert list(port.latest.value.data) == good
    # malformed CDR does not even leave the foreign participant: Cyclone DDS checks it
    assert writer("raw", topic, MALFORMED)[0] == "refused"
    # floods: NaN at up to 10 kHz, then 10⁶ numbers back to back; the component keeps its period
    for command in [("data", topic, nan, FLOOD_SAMPLES, FLOOD_HZ), ("big", topic, HUGE, 4)]:
        keeps_its_period(node, port, writer, command)
        wait_for(lambda n=refused: port.refused > n, f"{port.full_name} refuses the flood")
        refused = port.refused
    assert list(port.latest.value.data) == good
    assert refusal_warnings(caplog, port) == 1  # one episode so far
    assert port.refusals.episodes == 1
    # a good value ends the episode; the next bad one starts another (one more warning)
    again = [-0.75, *good[1:]]  # (a planner's clock still before its first phase)
    writer("data", topic, again, 1, 0.0)
    wait_for(lambda: list(port.latest.value.data) == again, "a good value after the flood")
    writer("data", topic, nan, 1, 0.0)
    wait_for(lambda: refusal_warnings(caplog, port) == 2, "a second episode, warned")
    assert port.refusals.episodes == 2
    assert list(port.latest.value.data) == again


@pytest.mark.parametrize("node", COMPONENTS, indirect=True)
def test_every_in_port_refuses_what_a_foreign_writer_sends(
    node: Node, writer: Writer, caplog: pytest.LogCaptureFixture
) -> None:
    component = node.component
    layouts = port_catalog().ports(component.name)
    caplog.set_level(logging.INFO, logger="redundancy.rtc")
    period = Period(node)
    for port in component.in_ports.values():
        attack(node, writer, port, layouts[port.name], caplog)
    assert component.state is ComponentState.ACTIVE and node.thread.is_alive()
    refused = component.refused_samples
    assert set(refused) == set(component.in_ports) and min(refused.values()) >= 8, refused
    kept, text = period.kept()
    assert kept, text
    if isinstance(component, RedundancySolutionCoreComponent):
        state_out = component.state_out
        column = component.state_layout.header["refused"]
        total = sum(refused.values())
        wait_for(
            lambda: state_out.last is not None and state_out.last.value.data[column] == total,
            "state_out counts the refused samples",
        )


@pytest.mark.parametrize("node", ["RedundancySolutionCore"], indirect=True)
def test_malformed_requests_get_an_error_reply_and_the_core_serves_on(
    node: Node, writer: Writer, namespace: str, caplog: pytest.LogCaptureFixture
) -> None:
    from redundancy.components.config_codec import LimitValueIdl, RedundantLimitIdl, RightLeftIdl

    service = f"{namespace}/RedundancySolutionCore/toRedundancy"
    assert isinstance(node.component, RedundancySolutionCoreComponent)
    core = node.component.core
    seq = iter(range(1, 1000))
    mode, calls = core.mode, core.config_calls

    def call(**fields: Any) -> tuple[Any, ...]:
        answer: tuple[Any, ...] = writer("request", service, fields, next(seq))
        return answer

    # no such operation (a public method of the core that is no operation included)
    for name in ["bogus", "", "execute", "service_state", "_served", "x" * 5000]:
        reply = call(operation=name)
        assert reply[:2] == ("reply", CallStatus.UNKNOWN_OPERATION), reply
    # arguments out of their range: the core refuses with a ReturnID (status OK)
    reply = call(operation="selectMode", mode=999)
    assert reply[1] == CallStatus.OK and reply[3] != 0, reply
    nan_limit = RedundantLimitIdl(rightElbow=LimitValueIdl(math.nan, 0.0))
    reply = call(operation="setRedundantAxesLimit", limit=nan_limit)
    assert reply[1] == CallStatus.OK and reply[3] != 0, reply
    offset = [[math.nan] * 4, [0.0] * 4, [0.0] * 4]
    reply = call(operation="setControlPointOffset", type=RightLeftIdl.LEFT, offset=offset)
    assert reply[1] == CallStatus.OK and reply[3] != 0, reply
    # named forms: an unknown axis is the core's to refuse; a name twice, an empty name, more
    # than MAX_NAMED_AXES entries are refused by the codec
    from redundancy.components.config_codec import MAX_NAMED_AXES, NamedAxisIdl

    reply = call(operation="selectRedundancy", named=True, axes=[NamedAxisIdl("bogus", True)])
    assert reply[1] == CallStatus.OK and reply[3] != 0, reply
    twice = [NamedAxisIdl("vehicle_x", True), NamedAxisIdl("vehicle_x", False)]
    many = [NamedAxisIdl(f"a{k}", True) for k in range(MAX_NAMED_AXES + 1)]
    for axes in (twice, [NamedAxisIdl("", True)], many):
        reply = call(operation="selectRedundancy", named=True, axes=axes)
        assert reply[:2] == ("reply", CallStatus.BAD_REQUEST), reply
    # a request of 100 kB: refused undecoded
    reply = call(operation="selectMode" + "!" * 100_000)
    assert reply[:2] == ("reply", CallStatus.BAD_REQUEST) and "bytes" in reply[2], reply
    # malformed CDR — an enum beyond RightLeft, garbage, a truncated header — does not even
    # leave the foreign participant: Cyclone DDS checks every sample against its type
    k = next(seq)
    left = foreign.request_bytes({"operation": "selectMode", "type": RightLeftIdl.LEFT}, k)
    right = foreign.request_bytes({"operation": "selectMode", "type": RightLeftIdl.RIGHT}, k)
    (where,) = [i for i in range(len(left)) if left[i] != right[i]]
    seven = bytearray(left)
    seven[where] = 7
    garbage = b"\x00\x01\x00\x00" + struct.pack("<Qq", foreign.GUID, k) + b"\xff" * 40
    for payload in (bytes(seven), garbage, b"\x00\x01"):
        assert writer("raw_request", service, payload, k)[0] == "refused"
    assert core.mode == mode and core.config_calls == calls + 4  # only four operations ran
    # the core serves on
    reply = call(operation="selectMode", mode=2, type=RightLeftIdl.LEFT, isHoldOtherArm=True)
    assert reply == ("reply", CallStatus.OK, "", 0, reply[4]), reply
    assert int(core.mode) == 2 and core.hold_other_arm
    assert node.component.state is ComponentState.ACTIVE and node.thread.is_alive()
    assert node.transport.refused_requests == {"RedundancySolutionCore.toRedundancy": 10}
    warnings = [r for r in caplog.records if "toRedundancy refuses a request" in r.getMessage()]
    assert len(warnings) == 2  # two episodes: before and after the three served calls
