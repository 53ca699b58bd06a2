import math

import pytest

from redundancy.rtc import (
    Clock,
    ConnectorPolicy,
    InPort,
    InProcessTransport,
    OutPort,
    WiringError,
    connect,
    disconnect,
)


def test_newest_keeps_only_the_newest_sample() -> None:
    out, inp = OutPort("out", int), InPort("inp", int)
    connect(out, inp)
    assert inp.read() is None
    assert not inp.is_new()
    out.write(1, 0.1)
    out.write(2, 0.2)
    assert inp.is_new()
    assert inp.pending == 1
    sample = inp.read()
    assert sample is not None
    assert (sample.value, sample.stamp) == (2, 0.2)
    assert not inp.is_new()
    again = inp.read()  # the newest value stays readable
    assert again is sample
    assert inp.read_all() == []


def test_fifo_queues_in_order_and_drops_the_oldest_when_full() -> None:
    out, inp = OutPort("out", int), InPort("inp", int)
    connect(out, inp, ConnectorPolicy.fifo(3))
    for value in range(5):
        out.write(value, float(value))
    assert inp.pending == 3
    assert inp.dropped == 2
    first = inp.read()
    assert first is not None and first.value == 2
    assert [s.value for s in inp.read_all()] == [3, 4]
    assert inp.read() is None
    assert not inp.is_new()
    latest = inp.latest
    assert latest is not None and latest.value == 4


def test_policy_validation() -> None:
    with pytest.raises(ValueError, match="length"):
        ConnectorPolicy("fifo", 0)
    with pytest.raises(ValueError, match="unknown policy"):
        ConnectorPolicy("lifo", 2)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="newest"):
        ConnectorPolicy("newest", 4)


def test_declared_policy_is_kept_unless_the_connection_gives_one() -> None:
    out = OutPort("out", int)
    keep = InPort("keep", int, policy=ConnectorPolicy.fifo(4))
    connect(out, keep)
    assert keep.policy == ConnectorPolicy.fifo(4)
    out2, override = OutPort("out2", int), InPort("override", int, policy=ConnectorPolicy.fifo(4))
    connect(out2, override, ConnectorPolicy())
    assert override.policy.kind == "newest"


def test_age_counts_from_reception_on_the_system_clock() -> None:
    clock = Clock(10.0)
    out, inp = OutPort("out", int), InPort("inp", int)
    connect(out, inp, transport=InProcessTransport(clock))
    assert inp.age(10.0) == math.inf
    out.write(7, stamp=9.5)  # stamped earlier than it arrives
    latest = inp.latest
    assert latest is not None
    assert latest.received == 10.0
    assert inp.age(10.25) == pytest.approx(0.25)
    assert latest.age(11.0) == pytest.approx(1.0)
    clock.now = 12.0
    out.write(8, stamp=12.0)
    assert inp.age(12.5) == pytest.approx(0.5)


def test_without_clock_arrival_time_is_the_stamp() -> None:
    out, inp = OutPort("out", int), InPort("inp", int)
    connect(out, inp)
    out.write(1, 3.0)
    assert inp.age(4.0) == pytest.approx(1.0)


def test_fan_out_delivers_to_every_target_and_to_several_connectors() -> None:
    out = OutPort("out", int)
    a, b, c = InPort("a", int), InPort("b", int), InPort("c", int, policy=ConnectorPolicy.fifo(8))
    connect(out, [a, b])
    connect(out, c)
    out.write(5, 0.0)
    out.write(6, 0.001)
    for port in (a, b):
        sample = port.read()
        assert sample is not None and sample.value == 6
    assert [s.value for s in c.read_all()] == [5, 6]
    assert out.write_count == 2
    assert out.last is not None and out.last.value == 6


def test_wiring_checks() -> None:
    out, inp = OutPort("out", int), InPort("inp", int)
    with pytest.raises(WiringError, match="carries int but inp expects float"):
        connect(out, InPort("inp", float))
    with pytest.raises(WiringError, match="not an out-port"):
        connect(inp, inp)  # type: ignore[arg-type]
    with pytest.raises(WiringError, match="no target"):
        connect(out, [])
    connect(out, inp)
    with pytest.raises(WiringError, match="already fed by 'out'"):
        connect(OutPort("other", int), inp)
    with pytest.raises(WiringError, match="twice"):
        connect(out, [InPort("x", int)] * 2)


def test_object_in_port_takes_any_value_type_and_subclasses_fit() -> None:
    connect(OutPort("out", bool), InPort("inp", int))  # bool is a subclass of int
    connect(OutPort("out", str), InPort("anything", object))


def test_disconnect_stops_delivery() -> None:
    out, inp = OutPort("out", int), InPort("inp", int)
    connector = connect(out, inp)
    disconnect(connector)
    assert not out.connected and not inp.connected
    out.write(1, 0.0)
    assert inp.read() is None


def test_invalid_port_names_are_rejected() -> None:
    with pytest.raises(ValueError, match="invalid port name"):
        OutPort("q.ref", int)
    with pytest.raises(ValueError, match="invalid port name"):
        InPort("1st", int)


def test_a_guarded_port_refuses_bad_offers_keeps_its_value_and_logs_once_per_episode(
    caplog: pytest.LogCaptureFixture,
) -> None:
    import logging

    inp: InPort[float] = InPort("x_in", float, "C")
    inp.set_guard(lambda v: None if math.isfinite(v) else f"{v} is not finite", max_length=1)
    assert inp.offer(1.0, 0.0, 0.0)
    with caplog.at_level(logging.INFO, logger="redundancy.rtc"):
        assert not inp.offer(math.nan, 0.1, 0.1)
        inp.refuse("too large", 0.2)
        assert not inp.offer(math.inf, 0.3, 0.3)
        assert inp.latest is not None and inp.latest.value == 1.0 and inp.age(0.3) == 0.3
        assert inp.offer(2.0, 0.4, 0.4)  # ends the episode
        assert not inp.offer(-math.inf, 0.5, 0.5)  # a second one
    assert inp.refused == 4 and inp.refusals.episodes == 2
    assert inp.refusals.last_reason == "-inf is not finite"
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 2 and "C.x_in refuses a sample: nan is not finite" in warnings[0]
    infos = [r.getMessage() for r in caplog.records if r.levelno == logging.INFO]
    assert infos == ["t=0.400 s: C.x_in accepts a sample again after 3 refused"]
    assert inp.received_count == 2


def test_an_unguarded_port_accepts_every_offer() -> None:
    inp: InPort[float] = InPort("x_in", float, "C")
    assert inp.offer(math.nan, 0.0, 0.0) and inp.refused == 0
