"""``redundancy component NAME --system FILE``: one component of a system file, in this process.

Builds the component ``NAME`` of the system file (its type, ``config:`` and ``--param``
overrides), connects every port that a connection of the file touches through the DDS
transport (:func:`redundancy.rtc.dds.build_node`; out-ports no connection names are
published too), announces its lifecycle state on ``rt/<ns>/NAME/_state``, optionally waits
for its peers (``--wait-peers``: the start barrier), activates it and steps it at the
system's period in real time — sleeping in the transport, which answers service requests
meanwhile — until SIGINT/SIGTERM or ``--duration`` seconds. Then it deactivates the
component and deletes its DDS participant (the other processes see it leave at once).

The other components run in other processes (``redundancy component`` each, or
:func:`redundancy.apps.distributed.launch` for all of them), on this machine or others: the
topics are ``rt/<namespace>/<component>/<port>``, the services ``rq/…Request`` /
``rr/…Reply`` (``docs/dds.md``).

Exit status: 0 after a clean stop, 1 if the component ended in its error state or DDS is not
available, 2 for a bad system file, component name or option.

Only the standard library is imported at module level (``redundancy --help`` stays fast).
"""

from __future__ import annotations

import argparse
import importlib
import json
import logging
import math
import os
import re
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from redundancy.apps.arguments import (
    add_namespace_option,
    add_period_option,
    add_robot_option,
    add_system_option,
    dds_domain,
    fraction,
    positive_float,
)

if TYPE_CHECKING:
    from redundancy.rtc import (
        Component,
        ExecutionContext,
        RealTimeExecutionContext,
        SteppedExecutionContext,
        System,
        SystemDescription,
    )
    from redundancy.rtc.dds import DdsTransport
    from redundancy.rtc.jitter import JitterModel

__all__ = [
    "DEFAULT_IMPORTS",
    "DESCRIPTION",
    "HELP",
    "NAME",
    "SYSTEM_FILE",
    "configure",
    "parse_params",
    "run",
    "slot_offset_s",
]

NAME = "component"
HELP = "run one component of a system file in its own process, over DDS"
DESCRIPTION = """\
Run the component NAME of a system file in this process, connected to the other components
(other processes, on this machine or others) through DDS (Eclipse Cyclone DDS): its
out-ports publish ROS 2 topics rt/<namespace>/<component>/<port>, its in-ports subscribe to
the topics of the out-ports that feed them, its service ports use rq/.../<port>Request and
rr/.../<port>Reply. The component is stepped at the system's period in real time until
SIGINT/SIGTERM or --duration seconds.

By default DDS stays on the loopback interface with multicast off (the shipped Cyclone DDS
configuration; CYCLONEDDS_URI, REDUNDANCY_DDS_INTERFACE and REDUNDANCY_DDS_PEERS select
another). Every process of one system must use the same --namespace, --domain and
--transport. Exit status 0 after a clean stop, 1 if the component ended in its error state,
2 for a bad system file, name or option. See docs/dds.md."""

SYSTEM_FILE = Path(__file__).resolve().parent.parent / "components" / "data" / "sample_system.yaml"
"""The bundled sample system file (the default of ``--system``)."""

DEFAULT_IMPORTS = ("redundancy.components",)
"""Modules imported to register component types when ``--import`` is not given."""

TRANSPORTS = ("dds", "dds_timed")
_NUMBER = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")
PARENT_CHECK_S = 0.5
"""How often ``--exit-with-parent`` checks that the parent process is alive [s]."""


def configure(parser: argparse.ArgumentParser) -> None:
    """Options of ``redundancy component``."""
    parser.add_argument("name", metavar="NAME", help="the component (its name in the file)")
    add_system_option(parser, SYSTEM_FILE)
    add_robot_option(
        parser, None, "the system file's robot parameter; default: the file's, smartpal5"
    )
    parser.add_argument(
        "--transport",
        choices=TRANSPORTS,
        default=None,
        help="dds: ROS 2 std_msgs/Float64MultiArray (no time stamp); dds_timed: with the "
        "writer's stamp (default: the file's transport if it is one of them, else dds)",
    )
    add_namespace_option(parser, "topic namespace (default: $REDUNDANCY_DDS_NAMESPACE, else none)")
    parser.add_argument(
        "--domain",
        type=dds_domain,
        default=None,
        metavar="N",
        help="DDS domain id (default: $REDUNDANCY_DDS_DOMAIN, $ROS_DOMAIN_ID, else 0)",
    )
    parser.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        metavar="S",
        help="stop after S seconds (default: run until SIGINT/SIGTERM)",
    )
    add_period_option(parser, None, "execution period [s] (default: the system file's)")
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="set a parameter of the component (VALUE in YAML: 0.01, true, [1, 2], text); "
        "repeatable, applied after the file's config",
    )
    parser.add_argument(
        "--timeout",
        type=positive_float,
        default=None,
        metavar="S",
        help="service-call time-out [s] (default: $REDUNDANCY_DDS_TIMEOUT_S, else 1)",
    )
    parser.add_argument(
        "--epoch",
        type=float,
        default=None,
        metavar="UNIX_S",
        help="start the clock at (wall time - UNIX_S) so that every process of a system shares "
        "a time base (default: the clock starts at 0)",
    )
    parser.add_argument(
        "--align",
        action="store_true",
        help="with --epoch: start each cycle at epoch + k·period + its slot, the slot being "
        "this component's place i of n in the file's execution order times period/n, so "
        "that the processes take turns in that order as the components of one process do",
    )
    parser.add_argument(
        "--slot",
        type=fraction,
        default=None,
        metavar="F",
        help="with --align: step at F·period into each period instead (0 ≤ F < 1)",
    )
    parser.add_argument(
        "--rt-priority",
        type=int,
        default=None,
        metavar="N",
        help="run with real-time scheduling (SCHED_FIFO priority N, 1-99) so that other work on "
        "the machine cannot delay the cycles; where that is not permitted, a raised nice "
        "value, else the normal priority (the log says which). Default: normal scheduling",
    )
    parser.add_argument(
        "--jitter",
        type=jitter_model,
        default=None,
        metavar="SPEC",
        help="inject seeded late, skipped, doubled and overrunning cycles (tests, benchmarks): "
        "e.g. 'late=0.1:1-3,skip=0.02,double=0.02,overrun=0.01:1-5,seed=7' (rates per "
        "cycle, ranges in periods; see redundancy.rtc.jitter)",
    )
    parser.add_argument(
        "--import",
        dest="imports",
        action="append",
        default=[],
        metavar="MODULE",
        help="import MODULE to register component types (repeatable; default: "
        "redundancy.components)",
    )
    parser.add_argument(
        "--setup",
        default=None,
        metavar="MODULE:FUNCTION",
        help="call FUNCTION(component) after the component is built, before it is activated",
    )
    parser.add_argument(
        "--wait-peers",
        type=float,
        default=0.0,
        metavar="S",
        help="start barrier: before activating, wait up to S seconds until every port and "
        "service the system file connects to another process has discovered its peer and "
        "every other component of the file is built (its rt/<ns>/<name>/_state topic); "
        "default: 0, start at once",
    )
    parser.add_argument(
        "--ready-file",
        type=Path,
        default=None,
        metavar="PATH",
        help="write this process's pid to PATH once the component is active",
    )
    parser.add_argument(
        "--exit-with-parent",
        action="store_true",
        help="stop when the parent process exits (used by the distributed launcher)",
    )
    parser.add_argument(
        "--log-level",
        default="INFO",
        choices=("DEBUG", "INFO", "WARNING", "ERROR"),
        help="logging level (default: INFO)",
    )


def parse_params(items: Sequence[str]) -> dict[str, Any]:
    """``["a=1", "b=[1, 2]", "c=text"]`` → ``{"a": 1, "b": [1, 2], "c": "text"}`` (YAML values;
    ``1e-3`` is a number).

    Raises:
        ValueError: an item without ``=`` or with an empty key.
    """
    import yaml

    params: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"expected KEY=VALUE, got {item!r}")
        value: Any = yaml.safe_load(text) if text.strip() else ""
        if isinstance(value, str) and _NUMBER.match(value.strip()):
            value = float(value)
        params[key] = value
    return params


def _load_setup(spec: str) -> Callable[[Component], object]:
    module_name, sep, function_name = spec.partition(":")
    if not sep or not module_name or not function_name:
        raise ValueError(f"expected --setup MODULE:FUNCTION, got {spec!r}")
    function = getattr(importlib.import_module(module_name), function_name, None)
    if not callable(function):
        raise ValueError(f"{spec!r} is not a function")
    setup: Callable[[Component], object] = function
    return setup


def raise_priority(priority: int) -> str:
    """Real-time scheduling for this process (SCHED_FIFO at ``priority``, clamped to 1–99); where
    that is refused, nice −10; else nothing. What it got, for the log. Linux keeps 5 % of every
    second for other work (``kernel.sched_rt_runtime_us``), so a runaway cycle cannot lock the
    machine."""
    level = max(1, min(99, int(priority)))
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(level))
        return f"SCHED_FIFO priority {level}"
    except (AttributeError, OSError) as error:
        fifo_error = error
    try:
        os.setpriority(os.PRIO_PROCESS, 0, -10)
        return f"nice -10 (SCHED_FIFO refused: {fifo_error})"
    except (AttributeError, OSError) as error:
        return f"normal priority (SCHED_FIFO refused: {fifo_error}; nice refused: {error})"


def jitter_model(text: str) -> JitterModel:
    """``--jitter``: a :class:`~redundancy.rtc.jitter.JitterModel` text."""
    from redundancy.rtc.jitter import JitterModel

    try:
        return JitterModel.parse(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def slot_offset_s(description: SystemDescription, name: str, period_s: float) -> float:
    """Where in each period component ``name`` steps under ``--align`` [s]: its place ``i``
    of ``n`` in the execution order times ``period_s / n``."""
    order = list(description.order)
    return order.index(name) * period_s / len(order) if name in order else 0.0


def _align(epoch: float, period_s: float, offset: float) -> float:
    """Sleep until the next start of this component's slot, ``offset`` [s] into a period
    counted from ``epoch`` (``--align``); the clock time of that start (seconds since
    ``epoch``)."""
    now = time.time() - epoch
    tick = math.ceil((now - offset) / period_s) * period_s + offset
    time.sleep(max(0.0, tick - (time.time() - epoch)))
    return tick


def _write_ready(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    partial.write_text(f"{os.getpid()}\n", encoding="utf-8")
    partial.replace(path)


def run(args: argparse.Namespace) -> int:
    """``redundancy component``: see :data:`DESCRIPTION`."""
    name: str = args.name
    logging.basicConfig(
        level=getattr(logging, args.log_level),
        stream=sys.stderr,
        format=f"%(asctime)s {name}[%(process)d] %(levelname)s %(name)s: %(message)s",
    )
    log = logging.getLogger("redundancy.component")
    prefix = f"redundancy component {name}"
    if args.rt_priority is not None:  # before DDS starts its threads: they inherit it
        log.info("scheduling: %s", raise_priority(args.rt_priority))
    try:
        params = parse_params(args.param)
        for module in args.imports or DEFAULT_IMPORTS:
            importlib.import_module(module)
        setup = _load_setup(args.setup) if args.setup else None
    except (ImportError, ValueError) as error:
        print(f"{prefix}: {error}", file=sys.stderr)
        return 2

    from redundancy.rtc import Clock, SystemFileError, read_system_file
    from redundancy.rtc.dds import DdsOptions, DdsTransport, DdsUnavailable, build_node

    try:
        given = {"robot": args.robot} if args.robot is not None else None
        description = read_system_file(args.system, given)
    except SystemFileError as error:
        print(f"{prefix}: {error}", file=sys.stderr)
        return 2
    transport_name = args.transport or (
        description.transport if description.transport in TRANSPORTS else "dds"
    )
    overrides: dict[str, Any] = {"timed": transport_name == "dds_timed"}
    if args.namespace is not None:
        overrides["namespace"] = args.namespace
    if args.domain is not None:
        overrides["domain_id"] = args.domain
    if args.timeout is not None:
        overrides["service_timeout_s"] = args.timeout
    try:
        options = DdsOptions.from_env(**overrides)
    except ValueError as error:
        print(f"{prefix}: {error}", file=sys.stderr)
        return 2
    clock = Clock()
    try:
        transport = DdsTransport(clock, options, local={name})
    except DdsUnavailable as error:
        print(f"{prefix}: {error}", file=sys.stderr)
        return 1
    try:
        try:
            system = build_node(description, name, transport, config=params)
        except SystemFileError as error:
            print(f"{prefix}: {error}", file=sys.stderr)
            return 2
        component = system.components[0]
        if setup is not None:
            setup(component)
        period = args.period if args.period is not None else description.period_s
        return _serve(component, system, description, transport, period, args, log)
    finally:
        transport.close()


def _serve(
    component: Component,
    system: System,
    description: SystemDescription,
    transport: DdsTransport,
    period: float,
    args: argparse.Namespace,
    log: logging.Logger,
) -> int:
    """Activate, step until stopped, deactivate; the exit status."""
    from redundancy.rtc import ComponentState, RealTimeExecutionContext
    from redundancy.rtc.dds import StateAnnouncer, execution_context

    stopping: list[str] = []
    context: SteppedExecutionContext | RealTimeExecutionContext | None = None
    announcer: StateAnnouncer | None = None
    others = [c.name for c in description.components if c.name != component.name]

    def stop(signum: int, frame: FrameType | None) -> None:
        stopping.append(signal.Signals(signum).name)
        if context is not None:
            context.stop()
        transport.wake()

    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        if args.epoch is not None:
            system.clock.now = time.time() - args.epoch
        announcer = StateAnnouncer(component, transport)
        announcer.update()
        if args.wait_peers > 0:
            _wait_for_peers(transport, others, args.wait_peers, log, lambda: bool(stopping))
        if stopping:
            return 0
        component.activate()
        if args.epoch is not None:
            system.clock.now = time.time() - args.epoch
        announcer.update()
        context = execution_context(system, "realtime", period)
        if isinstance(context, RealTimeExecutionContext):
            # a shared time base is kept through a stall: the passed cycles are dropped
            context.keep_time_base = args.epoch is not None
        if args.jitter is not None:
            context.set_jitter(args.jitter)
            log.info("injected jitter: %s", args.jitter.describe())
        context.add_step_listener(announcer.update)
        if args.exit_with_parent:
            _watch_parent(context, period, stopping)
        if args.ready_file is not None:
            _write_ready(args.ready_file)
        log.info(
            "running %s (%s) on %r, period %g s, %s",
            component.name,
            type(component).__name__,
            transport,
            period,
            f"for {args.duration:g} s" if args.duration else "until stopped",
        )
        remaining = args.duration if args.duration is not None else math.inf
        if args.align and args.epoch is not None:
            offset = (
                args.slot * period
                if args.slot is not None
                else slot_offset_s(description, component.name, period)
            )
            tick = _align(args.epoch, period, offset)
            context.start_time = system.clock.now = tick
        while not stopping and remaining >= period - 1e-9:
            before = context.steps
            context.run(min(remaining, 3600.0))
            covered = context.steps - before  # run or dropped after a stall
            remaining -= covered * period
            if covered == 0:
                break
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if component.state is ComponentState.ACTIVE:
            component.deactivate()
        if announcer is not None:
            announcer.update()
    overruns = getattr(context, "overruns", 0)
    worst = getattr(context, "worst_overrun_s", 0.0)
    steps = context.steps if context is not None else 0
    why = f"on {stopping[0]}" if stopping else "after its duration"
    dropped = getattr(context, "dropped_cycles", 0)
    log.info(
        "stopped %s: %d steps, %d overruns (worst %.3f ms), %d cycles dropped",
        why,
        steps,
        overruns,
        worst * 1e3,
        dropped,
    )
    if context is not None and context.jitter is not None:
        injected = context.jitter_counts().get(component.name, {})
        log.info("injected jitter events: %s", json.dumps(injected))
    if component.state is ComponentState.ERROR:
        error = component.last_error
        log.error("%s ended in ERROR: %s", component.name, error.message if error else "?")
        return 1
    return 0


def _wait_for_peers(
    transport: DdsTransport,
    others: Sequence[str],
    timeout_s: float,
    log: logging.Logger,
    stop: Callable[[], bool],
) -> None:
    """The start barrier: every peer endpoint discovered, every other component of the file
    built and initialized (its ``_state`` INACTIVE or more), within ``timeout_s``."""
    from redundancy.rtc.dds import wait_for_components

    deadline = time.monotonic() + timeout_s
    missing = transport.wait_for_peers(timeout_s, stop)
    remaining = max(0.0, deadline - time.monotonic())
    absent = wait_for_components(transport, others, remaining, stop=stop)
    if (missing or absent) and not stop():
        log.warning(
            "starting after %g s without %s",
            timeout_s,
            "; ".join([*missing, *(f"component {name}" for name in absent)]),
        )


def _watch_parent(context: ExecutionContext, period: float, stopping: list[str]) -> None:
    parent = os.getppid()
    every = max(1, round(PARENT_CHECK_S / period))

    def check(now: float) -> None:
        if context.steps % every == 0 and os.getppid() != parent:
            stopping.append("parent exit")
            context.stop()

    context.add_step_listener(check)
