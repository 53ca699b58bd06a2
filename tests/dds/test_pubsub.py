"""Data ports between processes: every port type, both variants, late joiners, staleness,
and a whole system over DDS in one process."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from redundancy.rtc import (
    Clock,
    Component,
    ComponentRegistry,
    InPort,
    OutPort,
    System,
    TimedDoubleSeq,
    WiringError,
    connect,
    parse_system,
)
from redundancy.rtc.dds import DdsOptions, DdsTransport, execution_context, monitor

from .helpers import PUBLISHER, echo_main, port_values, publish_main


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.shape == b.shape and bool(np.array_equal(a, b))
    return type(a) is type(b) and a == b


@pytest.mark.parametrize("timed", [False, True], ids=["Float64MultiArray", "timed"])
def test_every_port_type_crosses_processes_exactly(
    timed: bool, domain: int, namespace: str, child: Callable[..., Any]
) -> None:
    with DdsTransport(
        Clock(7.0), DdsOptions(namespace=namespace, domain_id=domain, timed=timed), local=["Sub"]
    ) as dds:
        expected = port_values()
        ports = {name: dds.observe(f"{PUBLISHER}.{name}", vt) for name, (vt, _) in expected.items()}
        child(publish_main, domain, namespace, timed, 1)
        assert dds.wait_until(lambda: all(p.latest for p in ports.values()), 10.0)
        assert len(expected) > 35  # every layout of the port catalog, and the other types
        for name, (_, value) in expected.items():
            sample = ports[name].latest
            assert sample is not None
            assert sample.received == 7.0  # arrival on the reader's clock
            if isinstance(value, TimedDoubleSeq):
                assert sample.value.data == value.data, name
                assert sample.value.tm == (value.tm if timed else 7.0), name
                assert sample.stamp == sample.value.tm
            else:
                assert _equal(sample.value, value), name
                assert sample.stamp == (3.75 if timed else 7.0)
        assert set(dds.topics.values()) == {dds.data_type_name}


def test_a_late_joiner_gets_the_newest_value(
    domain: int, namespace: str, child: Callable[..., Any]
) -> None:
    child(publish_main, domain, namespace, False, 5)  # counter written 1..5, then waits
    with DdsTransport(
        Clock(), DdsOptions(namespace=namespace, domain_id=domain), local=["Sub"]
    ) as dds:
        counter = dds.observe(f"{PUBLISHER}.counter")
        assert dds.wait_until(lambda: counter.latest is not None, 10.0)
        time.sleep(0.2)
        dds.poll()
        assert counter.received_count == 1  # TRANSIENT_LOCAL, depth 1: only the newest
        assert counter.read().value.data == (5.0,)  # type: ignore[union-attr]


def test_staleness_and_round_trip_through_an_echo(
    domain: int, namespace: str, child: Callable[..., Any]
) -> None:
    clock = Clock()
    with DdsTransport(
        clock, DdsOptions(namespace=namespace, domain_id=domain), local=["Ping"]
    ) as dds:
        out: OutPort[TimedDoubleSeq] = OutPort("out", TimedDoubleSeq, "Ping")
        connect(out, InPort("in", TimedDoubleSeq, "Echo"), transport=dds)
        back: InPort[TimedDoubleSeq] = InPort("in", TimedDoubleSeq, "Ping")
        connect(OutPort("out", TimedDoubleSeq, "Echo"), back, transport=dds)
        assert back.age(clock.now) == float("inf")  # nothing yet
        child(echo_main, domain, namespace, False)
        assert dds.wait_until(lambda: dds.matched_readers("Ping.out") > 0, 10.0)
        assert dds.wait_until(lambda: dds.matched_writers(back) > 0, 10.0)
        for k in range(1, 21):
            clock.now = 0.01 * k
            out.write(TimedDoubleSeq(clock.now, [float(k)]), clock.now)
            assert dds.wait_until(
                lambda k=k: back.latest is not None and back.latest.value.data[0] == k, 5.0
            )
        assert back.age(clock.now) == 0.0  # arrived at this clock time
        clock.now += 0.5  # nothing new for 0.5 s: the newest value is 0.5 s old
        dds.poll()
        assert back.age(clock.now) == pytest.approx(0.5)
        assert back.read().value.data == (20.0,)  # type: ignore[union-attr]


class _Writer(Component):
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.y_out = self.add_out_port("y_out", TimedDoubleSeq)

    def on_execute(self, now: float) -> None:
        self.y_out.write(TimedDoubleSeq(now, [now * 2.0]), now)


class _Reader(Component):
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.x_in = self.add_in_port("x_in", TimedDoubleSeq)
        self.seen: list[tuple[float, float, float]] = []

    def on_execute(self, now: float) -> None:
        sample = self.x_in.read()
        if sample is not None:
            self.seen.append((now, sample.value.data[0], self.x_in.age(now)))


def test_a_system_file_on_dds_in_one_process(domain: int, namespace: str, monkeypatch: Any) -> None:
    registry = ComponentRegistry()
    registry.register(_Writer, "Writer")
    registry.register(_Reader, "Reader")
    monkeypatch.setenv("REDUNDANCY_DDS_NAMESPACE", namespace)
    text = """
transport: dds
components:
  - {name: W, type: Writer}
  - {name: R, type: Reader}
data_connections:
  - {from: W.y_out, to: R.x_in}
execution: {period_s: 0.01, order: [W, R]}
"""
    system = System.from_description(parse_system(text), registry)
    assert isinstance(system.transport, DdsTransport)
    try:
        observed = monitor(parse_system(text), system.transport)
        context = execution_context(system, "stepped")
        context.activate()
        context.run(0.1)
        reader = system["R"]
        assert isinstance(reader, _Reader)
        # every value arrives, one step later (polled after each step), with age one period
        assert [round(v, 9) for _, v, _ in reader.seen] == [round(0.02 * k, 9) for k in range(9)]
        assert all(age == pytest.approx(0.01) for *_, age in reader.seen)
        assert observed["W.y_out"].latest is not None
        assert system.transport.topics == {
            f"rt/{namespace}/W/y_out": "std_msgs::msg::dds_::Float64MultiArray_"
        }
    finally:
        system.transport.close()


def test_unsupported_port_types_are_refused(transport: DdsTransport) -> None:
    with pytest.raises(WiringError, match="cannot carry dict"):
        connect(OutPort("o", dict, "Tester"), InPort("i", dict, "X"), transport=transport)
