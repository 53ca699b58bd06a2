"""Issue 5: round-trip latency over DDS (Cyclone DDS, loopback, the shipped configuration).

Two processes on this machine, each with its own :class:`~redundancy.rtc.dds.DdsTransport`
(one participant per process, as ``redundancy component`` runs them):

* **port hop** — ping-pong: this process writes a ``TimedDoubleSeq`` of 23 doubles (the size of
  ``q_ref_out``) on an out-port; the echo process waits on its transport, reads its in-port and
  writes the value back on its own out-port; this process waits until its in-port has it.
  Round trip = two port hops (publish, deliver, ``InPort.receive``, read), so one hop is about
  half. Measured for both wire types: ``std_msgs/Float64MultiArray`` (``dds``) and
  ``TimedFloat64MultiArray`` (``dds_timed``).
* **service call** — a required service port calls ``RedundancyConfig`` operations on a provider
  in the other process, which serves as a component process does (sleeping in
  :meth:`~redundancy.rtc.dds.DdsTransport.sleep`, which answers requests as they arrive); the
  provider does nothing but return ``ReturnID(0, "ok")``, so the figure is the transport's:
  encode, request, decode, call, reply, match. ``selectMode`` (the smallest request) and
  ``setRedundantAxesLimit`` (the largest).

Each figure is the median and the 99th percentile of ``n`` round trips (``perf_counter_ns``
around each), after warm-up round trips, garbage collector off.

Run alone: ``python -m benchmarks.dds_latency [--quick]``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._timing import no_gc
from .report import table

__all__ = ["Latency", "measure", "section"]

NAMESPACE = "bench_dds"
VALUES = 23
"""Doubles per port value (``q_ref_out`` of SmartPal5's virtual model)."""
CHILD_LIFETIME_S = 120.0
SPAWN = multiprocessing.get_context("spawn")


@dataclass(frozen=True)
class Latency:
    """Round-trip figures [µs] of ``n`` calls."""

    name: str
    median_us: float
    p99_us: float
    n: int

    @classmethod
    def of(cls, name: str, samples_ns: Sequence[int]) -> Latency:
        a = np.asarray(samples_ns, dtype=np.float64) * 1e-3
        return cls(name, float(np.median(a)), float(np.percentile(a, 99)), int(a.size))


def _domain() -> int:
    text = os.environ.get("REDUNDANCY_DDS_DOMAIN")
    return int(text) if text else 100 + os.getpid() % 50


def _transport(domain: int, timed: bool, local: str) -> Any:
    from redundancy.rtc import Clock
    from redundancy.rtc.dds import DdsOptions, DdsTransport

    options = DdsOptions(namespace=NAMESPACE, domain_id=domain, timed=timed)
    return DdsTransport(Clock(), options, local=[local])


# ------------------------------------------------------------------------ child processes
def _echo(domain: int, timed: bool, ready: Any, stop: Any) -> None:
    from redundancy.rtc import InPort, OutPort, TimedDoubleSeq, connect

    dds = _transport(domain, timed, "Echo")
    try:
        inp: InPort[Any] = InPort("ping_in", TimedDoubleSeq, "Echo")
        connect(OutPort("ping_out", TimedDoubleSeq, "Ping"), inp, transport=dds)
        out: OutPort[Any] = OutPort("echo_out", TimedDoubleSeq, "Echo")
        connect(out, InPort("echo_in", TimedDoubleSeq, "Ping"), transport=dds)
        ready.set()
        deadline = time.monotonic() + CHILD_LIFETIME_S
        while not stop.is_set() and time.monotonic() < deadline:
            dds.wait(0.05)
            for sample in inp.read_all():
                out.write(sample.value, sample.stamp)
    finally:
        dds.close()


class _Provider:
    """A ``RedundancyConfig`` that does nothing: the call's cost is the transport's."""

    def _ok(self, *args: Any) -> Any:
        from redundancy.core.types import ReturnID

        return ReturnID(0, "ok")

    selectMode = _ok
    setRedundantAxesLimit = _ok


def _provide(domain: int, ready: Any, stop: Any) -> None:
    from redundancy.rtc import ProvidedService

    dds = _transport(domain, False, "Provider")
    try:
        dds.serve(ProvidedService("cfg", "RedundancyConfig", _Provider(), "Provider"))
        ready.set()
        deadline = time.monotonic() + CHILD_LIFETIME_S
        while not stop.is_set() and time.monotonic() < deadline:
            dds.sleep(0.01)  # as a component process: serve while sleeping, poll, step
    finally:
        dds.close()


class _Child:
    def __init__(self, target: Any, *args: Any) -> None:
        self.ready, self.stop = SPAWN.Event(), SPAWN.Event()
        self.process = SPAWN.Process(target=target, args=(*args, self.ready, self.stop))

    def __enter__(self) -> _Child:
        self.process.start()
        if not self.ready.wait(60.0):
            self.__exit__()
            raise RuntimeError("the benchmark's child process did not start")
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        self.process.join(5.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(2.0)


# ------------------------------------------------------------------------ measurements
def _port_hop(domain: int, timed: bool, n: int, warmup: int) -> list[int]:
    from redundancy.rtc import InPort, OutPort, TimedDoubleSeq, connect

    with _Child(_echo, domain, timed), _transport(domain, timed, "Ping") as dds:
        out: OutPort[Any] = OutPort("ping_out", TimedDoubleSeq, "Ping")
        connect(out, InPort("ping_in", TimedDoubleSeq, "Echo"), transport=dds)
        back: InPort[Any] = InPort("echo_in", TimedDoubleSeq, "Ping")
        connect(OutPort("echo_out", TimedDoubleSeq, "Echo"), back, transport=dds)
        if not dds.wait_until(
            lambda: dds.matched_readers("Ping.ping_out") > 0 and dds.matched_writers(back) > 0,
            30.0,
        ):
            raise RuntimeError("the echo process was not discovered")
        rng = np.random.default_rng(5)
        values = [TimedDoubleSeq(0.01 * k, rng.normal(size=VALUES)) for k in range(64)]
        clock = time.perf_counter_ns
        samples: list[int] = []
        with no_gc():
            for k in range(warmup + n):
                value = values[k % len(values)]
                start = clock()
                out.write(value, value.tm)
                while not back.is_new():
                    dds.wait(1.0)
                elapsed = clock() - start
                received = back.read()
                if received is None or received.value.data != value.data:
                    raise RuntimeError("the echo returned another value")
                if k >= warmup:
                    samples.append(elapsed)
        return samples


def _service(domain: int, n: int, warmup: int) -> dict[str, list[int]]:
    from redundancy.core.types import RightLeft
    from redundancy.rtc import RequiredService

    with _Child(_provide, domain), _transport(domain, False, "Caller") as dds:
        consumer: RequiredService[Any] = RequiredService("cfg", "RedundancyConfig", "Caller")
        channel = dds.client(consumer, "Provider", "cfg", timeout_s=5.0)
        consumer.bind(channel, "Provider.cfg")
        if not channel.wait_for_provider(30.0):
            raise RuntimeError("the provider process was not discovered")
        from redundancy.core import RedundancySolutionCore

        limits = RedundancySolutionCore(period=0.01).default_limits()
        calls = {
            "selectMode": ("selectMode", (0, RightLeft.DUAL, False)),
            "setRedundantAxesLimit": ("setRedundantAxesLimit", (limits,)),
        }
        clock = time.perf_counter_ns
        results: dict[str, list[int]] = {name: [] for name in calls}
        with no_gc():
            for k in range(warmup + n):
                for name, (operation, args) in calls.items():
                    start = clock()
                    reply = consumer.call(operation, *args)
                    elapsed = clock() - start
                    if reply.id != 0:
                        raise RuntimeError(f"{operation} failed: {reply}")
                    if k >= warmup:
                        results[name].append(elapsed)
        return results


def measure(quick: bool = False) -> list[Latency]:
    """Every figure of the module's documentation."""
    n, warmup = (300, 50) if quick else (3000, 300)
    domain = _domain()
    figures = [
        Latency.of(
            f"port hop ×2, {VALUES} doubles, Float64MultiArray (`dds`)",
            _port_hop(domain, False, n, warmup),
        ),
        Latency.of(
            f"port hop ×2, {VALUES} doubles, TimedFloat64MultiArray (`dds_timed`)",
            _port_hop(domain, True, n, warmup),
        ),
    ]
    for name, samples in _service(domain, n, warmup).items():
        figures.append(Latency.of(f"service call `RedundancyConfig.{name}`", samples))
    return figures


def section(quick: bool = False) -> list[str]:
    """The Markdown section (also printed as it is measured)."""
    figures = measure(quick)
    n = figures[0].n
    rows = [[f.name, f"{f.median_us:.0f}", f"{f.p99_us:.0f}"] for f in figures]
    hop = figures[0]
    lines = [
        f"### Issue 5 — DDS round trips over loopback ({n} each, two processes)",
        "",
        *table(["round trip", "median µs", "p99 µs"], rows),
        "",
        f"One port hop (write → DDS → `InPort.receive` in the other process) is about half a "
        f"ping-pong: ≈ {hop.median_us / 2:.0f} µs median. Cyclone DDS "
        "(shipped configuration: 127.0.0.1, multicast off), one participant per process; "
        "Python transport on both sides (encode, write, waitset wake-up, take, decode).",
    ]
    print("\n".join(lines), flush=True)
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.dds_latency",
        description="Round-trip latency of one port hop and of one service call over DDS.",
    )
    parser.add_argument("--quick", action="store_true", help="fewer round trips")
    args = parser.parse_args(argv)
    section(args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
