import logging

import pytest

from redundancy.rtc import (
    NEWEST,
    Component,
    ComponentState,
    ConnectorPolicy,
    LifecycleError,
    Parameter,
    ParameterError,
    PortDeclaration,
    SteppedExecutionContext,
    in_port,
    out_port,
)

from .helpers import Counter, Journal, Recorder


def test_lifecycle_transitions_call_the_callbacks_in_order() -> None:
    recorder = Recorder("r")
    assert recorder.state is ComponentState.CREATED
    recorder.initialize()
    assert recorder.state is ComponentState.INACTIVE
    recorder.execute(0.0)  # inactive: nothing happens
    recorder.activate()
    assert recorder.state is ComponentState.ACTIVE
    recorder.execute(0.0)
    recorder.execute(0.001)
    recorder.deactivate()
    assert recorder.state is ComponentState.INACTIVE
    assert recorder.journal.entries == [
        "r.on_initialize",
        "r.on_activated",
        "r.on_execute",
        "r.on_execute",
        "r.on_deactivated",
    ]
    assert recorder.executed == [0.0, 0.001]


def test_invalid_transitions_raise() -> None:
    recorder = Recorder("r")
    with pytest.raises(LifecycleError, match="cannot activate component 'r' in state CREATED"):
        recorder.activate()
    recorder.initialize()
    with pytest.raises(LifecycleError, match="expected CREATED"):
        recorder.initialize()
    with pytest.raises(LifecycleError):
        recorder.deactivate()
    with pytest.raises(LifecycleError, match="expected ERROR"):
        recorder.reset()


def test_exception_in_on_execute_goes_to_error_and_is_recorded(
    caplog: pytest.LogCaptureFixture,
) -> None:
    recorder = Recorder("r")
    recorder.initialize()
    recorder.activate()
    recorder.fail_at = 0.002
    with caplog.at_level(logging.ERROR, logger="redundancy.rtc"):
        for k in range(4):
            recorder.execute(k * 0.001)  # never raises
    assert recorder.state is ComponentState.ERROR
    record = recorder.last_error
    assert record is not None
    assert record.callback == "on_execute"
    assert record.time == pytest.approx(0.002)
    assert record.message == "RuntimeError: boom at 0.002"
    assert "Traceback" in record.traceback and "boom at 0.002" in record.traceback
    assert recorder.error_count == 1
    assert "'r' failed in on_execute at t=0.002000 s" in caplog.text
    assert recorder.errors_seen == pytest.approx([0.002, 0.003])  # on_error every cycle


def test_reset_brings_it_back_to_inactive() -> None:
    recorder = Recorder("r")
    recorder.initialize()
    recorder.activate()
    recorder.fail_at = 0.0
    recorder.execute(0.0)
    recorder.fail_reset = True
    recorder.reset()  # on_reset raises: stays in ERROR with a new record
    assert recorder.state is ComponentState.ERROR
    assert recorder.last_error is not None and recorder.last_error.callback == "on_reset"
    recorder.fail_reset = False
    recorder.reset()
    assert recorder.state is ComponentState.INACTIVE
    recorder.activate()
    recorder.execute(1.0)
    assert recorder.state is ComponentState.ACTIVE
    assert recorder.executed == [1.0]


def test_exceptions_in_activation_and_deactivation_go_to_error() -> None:
    class BadStart(Component):
        def on_activated(self) -> None:
            raise RuntimeError("no hardware")

    bad = BadStart("bad")
    bad.initialize()
    bad.activate()
    assert bad.state is ComponentState.ERROR
    assert bad.last_error is not None and bad.last_error.callback == "on_activated"


def test_error_is_isolated_and_the_others_keep_running() -> None:
    journal = Journal()
    first, failing, last = Recorder("a", journal), Recorder("b", journal), Recorder("c", journal)
    failing.fail_at = 0.002
    context = SteppedExecutionContext([first, failing, last], period_s=0.001)
    context.activate()
    context.run(0.005)
    assert failing.state is ComponentState.ERROR
    assert first.state is last.state is ComponentState.ACTIVE
    assert first.executed == last.executed == pytest.approx([0.0, 0.001, 0.002, 0.003, 0.004])
    assert failing.executed == pytest.approx([0.0, 0.001])
    failing.reset()
    failing.activate()
    context.run(0.002)
    assert failing.executed[-2:] == pytest.approx([0.005, 0.006])


def test_on_error_that_raises_is_reported_once(caplog: pytest.LogCaptureFixture) -> None:
    class Hopeless(Component):
        def on_execute(self, now: float) -> None:
            raise RuntimeError("first")

        def on_error(self, now: float) -> None:
            raise RuntimeError("second")

    hopeless = Hopeless("h")
    hopeless.initialize()
    hopeless.activate()
    with caplog.at_level(logging.ERROR, logger="redundancy.rtc"):
        for k in range(5):
            hopeless.execute(k * 0.001)
    assert caplog.text.count("failed in on_error") == 1
    assert hopeless.state is ComponentState.ERROR


def test_parameters_are_typed_with_defaults() -> None:
    recorder = Recorder("r")
    assert recorder.gain == 1.0 and recorder.enabled is True and recorder.label == "recorder"
    assert list(Recorder.parameters()) == ["gain", "enabled", "label", "weights"]
    recorder.configure({"gain": 2, "weights": [0.5, 2.0]})
    assert recorder.gain == 2.0 and isinstance(recorder.gain, float)
    assert recorder.weights == (0.5, 2.0)
    assert recorder.config == {
        "gain": 2.0,
        "enabled": True,
        "label": "recorder",
        "weights": (0.5, 2.0),
    }
    assert Recorder("other").gain == 1.0  # values belong to the instance


def test_parameter_errors() -> None:
    recorder = Recorder("r")
    with pytest.raises(
        ParameterError, match=r"Recorder has no parameter 'gian' \(parameters: gain"
    ):
        recorder.configure({"gian": 1.0})
    with pytest.raises(ParameterError, match=r"Recorder\.gain expects float, got str 'fast'"):
        recorder.configure({"gain": "fast"})
    with pytest.raises(ParameterError, match=r"Recorder\.enabled expects bool, got int 1"):
        recorder.configure({"enabled": 1})
    with pytest.raises(ParameterError, match="expects float, got bool"):
        recorder.gain = True
    with pytest.raises(ParameterError):  # nothing is set when one value is wrong
        recorder.configure({"label": "x", "gain": None})
    assert recorder.label == "recorder"


def test_parameter_with_a_converter() -> None:
    def positive(value: object) -> float:
        if not isinstance(value, int | float) or value <= 0:
            raise ValueError(f"expected a positive number of seconds, got {value!r}")
        return float(value)

    class Timed(Component):
        timeout_s = Parameter(float, 0.1, "staleness limit, seconds", convert=positive)

    timed = Timed("t")
    timed.configure({"timeout_s": 2})
    assert timed.timeout_s == 2.0
    with pytest.raises(ParameterError, match=r"Timed.timeout_s: expected a positive number"):
        timed.configure({"timeout_s": -1})


def test_ports_are_declared_once_with_valid_names() -> None:
    counter = Counter("c")
    assert counter.port_kind("count_out") == "out"
    assert counter.port_kind("nothing") is None
    with pytest.raises(ValueError, match="already has a port named 'count_out'"):
        counter.add_in_port("count_out", int)
    with pytest.raises(ValueError, match="invalid component name"):
        Counter("my.counter")
    assert counter.count_out.full_name == "c.count_out"


def test_class_declared_ports_are_made_per_instance_in_declaration_order() -> None:
    class Base(Component):
        a_in = in_port(float)
        b_out = out_port(int)

    class Derived(Base):
        c_in = in_port(str, ConnectorPolicy.fifo(4))
        b_out = out_port(int)  # redeclared: keeps its place
        gone_in = in_port(float)

    class Pruned(Derived):
        gone_in = None  # type: ignore[assignment]  # no longer a port

    one, two = Derived("one"), Derived("two")
    assert one.port_names() == ["a_in", "c_in", "gone_in", "b_out"]
    assert one.a_in is one.in_ports["a_in"] and one.b_out is one.out_ports["b_out"]
    assert one.a_in is not two.a_in  # each instance its own port
    assert one.c_in.full_name == "one.c_in" and one.c_in.value_type is str
    assert one.c_in.policy == ConnectorPolicy.fifo(4) and one.a_in.policy == NEWEST
    assert isinstance(Derived.a_in, PortDeclaration) and Derived.a_in.name == "a_in"
    assert "gone_in" not in Pruned("p").port_names()
    with pytest.raises(ValueError, match="already has a port named 'a_in'"):
        one.add_out_port("a_in", float)


def test_a_live_clock_reads_its_source_and_ignores_writes() -> None:
    from redundancy.rtc import LiveClock

    ticks = iter([1.5, 2.5])
    clock = LiveClock(lambda: next(ticks))
    clock.now = 99.0  # an execution context would set it: no effect
    assert (clock.now, clock.now) == (1.5, 2.5)
