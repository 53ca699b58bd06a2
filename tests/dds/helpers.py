"""Child-process programs of the DDS tests (started with ``multiprocessing``'s spawn method).

Each program builds its own :class:`~redundancy.rtc.dds.DdsTransport` in the given domain and
namespace, signals ``ready`` once its endpoints exist, serves until ``stop`` is set (or a
deadline passes: no child outlives its test) and closes the transport.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import redundancy.components.config_codec  # noqa: F401  (RedundancyConfig over DDS)
from redundancy.rtc import TimedDoubleSeq

LINGER_S = 20.0
"""A child never lives longer than this [s]."""

LOADED_S = 10.0
"""An upper bound [s] on a wall-clock wait (a time-out returning, a process stopping) that holds
on a fully loaded machine: tests bound waits by it, never by how fast an idle machine is."""

PUBLISHER = "Pub"
READER = "Sub"


def _transport(domain: int, namespace: str, timed: bool, local: Sequence[str]) -> Any:
    from redundancy.rtc import Clock
    from redundancy.rtc.dds import DdsOptions, DdsTransport

    return DdsTransport(
        Clock(), DdsOptions(namespace=namespace, domain_id=domain, timed=timed), local=local
    )


def port_values(seed: int = 1) -> dict[str, tuple[type[Any], Any]]:
    """One value per data port of the specification (``Component_port`` → (type, value)),
    plus one of every other carried type; stamps and data that DDS must carry exactly."""
    import numpy as np

    from redundancy.components.ports import port_catalog

    rng = np.random.default_rng(seed)
    values: dict[str, tuple[type[Any], Any]] = {}
    for k, (component, layout) in enumerate(port_catalog()):
        data = rng.normal(0.0, 300.0, len(layout)).tolist()
        data[0] = math.pi * (k + 1)  # not a short decimal: exactness matters
        values[f"{component}_{layout.port}"] = (
            TimedDoubleSeq,
            TimedDoubleSeq(12.5 + 0.25 * k, data),
        )
    values["scalar_float"] = (float, -1.0 / 3.0)
    values["scalar_int"] = (int, -(2**40) + 7)
    values["tuple_value"] = (tuple, (1e-300, -0.0, 5e300, math.e))
    values["list_value"] = (list, [0.1, 0.2, 0.30000000000000004])
    values["matrix_value"] = (np.ndarray, np.arange(12.0).reshape(3, 4) / 7.0)
    return values


def publish_main(
    domain: int,
    namespace: str,
    timed: bool,
    repeat: int,
    ready: Any,
    stop: Any,
) -> None:
    """Publish :func:`port_values` on ``rt/<ns>/Pub/<name>`` (the last one ``repeat`` times,
    counting up from 1 in its first element's place for the late-joiner test)."""
    from redundancy.rtc import InPort, OutPort, connect

    transport = _transport(domain, namespace, timed, [PUBLISHER])
    try:
        ports = {}
        for name, (value_type, _) in port_values().items():
            out: OutPort[Any] = OutPort(name, value_type, PUBLISHER)
            connect(out, InPort(name, value_type, READER), transport=transport)
            ports[name] = out
        counter: OutPort[Any] = OutPort("counter", TimedDoubleSeq, PUBLISHER)
        connect(counter, InPort("counter", TimedDoubleSeq, READER), transport=transport)
        for name, (_, value) in port_values().items():
            stamp = value.tm if isinstance(value, TimedDoubleSeq) else 3.75
            ports[name].write(value, stamp)
        for k in range(1, repeat + 1):
            counter.write(TimedDoubleSeq(float(k), [float(k)]), float(k))
        ready.set()
        _serve(transport, stop)
    finally:
        transport.close()


def _serve(transport: Any, stop: Any) -> None:
    deadline = time.monotonic() + LINGER_S
    while not stop.is_set() and time.monotonic() < deadline:
        transport.sleep(0.02)


class Calculator:
    """A provider of the (JSON) interface ``Calculator``."""

    def __init__(self, slow_s: float) -> None:
        self.slow_s = slow_s

    def add(self, a: float, b: float) -> float:
        return a + b

    def scale(self, values: list[float], factor: float = 2.0) -> list[float]:
        return [v * factor for v in values]

    def fail(self, text: str) -> None:
        raise ValueError(text)

    def slow(self) -> str:
        time.sleep(self.slow_s)
        return "late"


def provide_main(domain: int, namespace: str, slow_s: float, ready: Any, stop: Any) -> None:
    """Serve ``Recorder.cfg`` (a recording ``RedundancyConfig``), ``Core.toRedundancy`` (the
    real core), ``Tiago.toRedundancy`` (the real core on TIAGo++) and ``Calc.calc``
    (``Calculator``, JSON)."""
    from redundancy.core import RedundancySolutionCore
    from redundancy.model import load_robot
    from redundancy.rtc import ProvidedService

    from .toys import RecordingConfig

    transport = _transport(domain, namespace, False, ["Recorder", "Core", "Tiago", "Calc"])
    try:
        transport.serve(ProvidedService("cfg", "RedundancyConfig", RecordingConfig(), "Recorder"))
        core = RedundancySolutionCore(period=0.01)
        transport.serve(ProvidedService("toRedundancy", "RedundancyConfig", core, "Core"))
        tiago = RedundancySolutionCore(period=0.01, robot=load_robot("tiago_dual"))
        transport.serve(ProvidedService("toRedundancy", "RedundancyConfig", tiago, "Tiago"))
        transport.serve(ProvidedService("calc", "Calculator", Calculator(slow_s), "Calc"))
        ready.set()
        _serve(transport, stop)
    finally:
        transport.close()


def echo_main(domain: int, namespace: str, timed: bool, ready: Any, stop: Any) -> None:
    """``Echo``: write every value received from ``Ping.out`` back on ``Echo.out`` at once."""
    from redundancy.rtc import InPort, OutPort, connect

    transport = _transport(domain, namespace, timed, ["Echo"])
    try:
        inp: InPort[Any] = InPort("in", TimedDoubleSeq, "Echo")
        connect(OutPort("out", TimedDoubleSeq, "Ping"), inp, transport=transport)
        out: OutPort[Any] = OutPort("out", TimedDoubleSeq, "Echo")
        connect(out, InPort("in", TimedDoubleSeq, "Ping"), transport=transport)
        ready.set()
        deadline = time.monotonic() + LINGER_S
        while not stop.is_set() and time.monotonic() < deadline:
            transport.wait(0.05)
            for sample in inp.read_all():
                out.write(sample.value, sample.stamp)
    finally:
        transport.close()
