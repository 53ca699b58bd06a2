"""Start every component of a system file in its own process (``redundancy component``).

:func:`launch` starts one ``python -m redundancy.apps.cli component NAME --system FILE …``
process per component (or per name of ``components``), all on the same namespace, domain and
DDS variant, with a shared time base (``--epoch``: every process's clock reads the wall time
since the launch), ``--wait-peers`` (each activates its component once the peers of its
connections are discovered, so that all start together) and ``--exit-with-parent`` (a child
stops when the launcher dies). It waits until each one has activated its component (a ready
file per process) and returns the :class:`subprocess.Popen` objects by component name;
:func:`shutdown` stops them (SIGTERM, then SIGKILL after a grace period) and returns their
exit codes. :class:`Launch` does both as a context manager::

    with Launch("system.yaml", namespace="run1", log_dir=out / "logs") as processes:
        pids = {name: p.pid for name, p in processes.items()}
        ...                                   # observe, wait for the scenario to finish

:func:`warm_up` is a ``--setup`` function (``setup={name: WARM_UP}``) that loads, before the
component is activated, the compiled code its first cycle would otherwise load (the port
checks); :func:`process_stats` reads each process's closing line (steps, overruns) from its log.

Only the standard library is imported at module level.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import IO, Any

__all__ = [
    "WARM_UP",
    "Launch",
    "LaunchError",
    "ProcessStats",
    "component_command",
    "launch",
    "pids",
    "process_stats",
    "shutdown",
    "warm_up",
]

READY_TIMEOUT_S = 60.0
"""Default time allowed for every process to build and activate its component [s]."""
WAIT_PEERS_S = 30.0
"""Default time a process waits for its peers before activating anyway [s]."""
SHUTDOWN_GRACE_S = 20.0
"""Default time a process gets to stop after SIGTERM before it is killed [s]: a clean stop
takes well under a second, but on a fully loaded machine (load 7 on 2 CPUs) a process that had
logged its stop was seen to need more than 5 s to close DDS and exit."""

WARM_UP = "redundancy.apps.distributed:warm_up"
"""The ``--setup`` of :func:`warm_up`."""

Processes = dict[str, "subprocess.Popen[bytes]"]


class LaunchError(RuntimeError):
    """A component process exited, or did not become ready in time, while launching."""


def _param_text(value: Any) -> str:
    import json

    if isinstance(value, str):
        return value
    return json.dumps(value)  # JSON is YAML: lists, numbers, booleans, null


def component_command(
    system_file: str | Path,
    name: str,
    *,
    namespace: str = "",
    transport: str = "dds",
    domain_id: int | None = None,
    duration_s: float | None = None,
    period_s: float | None = None,
    params: Mapping[str, Any] | None = None,
    epoch: float | None = None,
    align: bool = False,
    slot: float | None = None,
    jitter: str | None = None,
    rt_priority: int | None = None,
    service_timeout_s: float | None = None,
    imports: Sequence[str] = (),
    setup: str | None = None,
    ready_file: Path | None = None,
    wait_peers_s: float | None = None,
    exit_with_parent: bool = True,
    log_level: str = "INFO",
    python: str | None = None,
) -> list[str]:
    """The command line of one ``redundancy component`` process (see its ``--help``)."""
    command = [python or sys.executable, "-m", "redundancy.apps.cli", "component", name]
    command += ["--system", str(system_file), "--transport", transport]
    command += ["--namespace", namespace, "--log-level", log_level]
    if domain_id is not None:
        command += ["--domain", str(domain_id)]
    if duration_s is not None:
        command += ["--duration", repr(float(duration_s))]
    if period_s is not None:
        command += ["--period", repr(float(period_s))]
    if epoch is not None:
        command += ["--epoch", repr(float(epoch))]
        if align:
            command.append("--align")
            if slot is not None:
                command += ["--slot", repr(float(slot))]
    if jitter is not None:
        command += ["--jitter", jitter]
    if rt_priority is not None:
        command += ["--rt-priority", str(int(rt_priority))]
    if service_timeout_s is not None:
        command += ["--timeout", repr(float(service_timeout_s))]
    for key, value in (params or {}).items():
        command += ["--param", f"{key}={_param_text(value)}"]
    for module in imports:
        command += ["--import", module]
    if setup is not None:
        command += ["--setup", setup]
    if ready_file is not None:
        command += ["--ready-file", str(ready_file)]
    if wait_peers_s is not None:
        command += ["--wait-peers", repr(float(wait_peers_s))]
    if exit_with_parent:
        command.append("--exit-with-parent")
    return command


def _component_names(system_file: Path) -> list[str]:
    from redundancy.rtc import read_system_file

    return [spec.name for spec in read_system_file(system_file).components]


def launch(
    system_file: str | Path,
    namespace: str = "",
    *,
    components: Iterable[str] | None = None,
    transport: str = "dds",
    domain_id: int | None = None,
    duration_s: float | None = None,
    period_s: float | None = None,
    params: Mapping[str, Mapping[str, Any]] | None = None,
    shared_clock: bool = True,
    epoch: float | None = None,
    align: bool = False,
    slots: Mapping[str, float] | None = None,
    jitter: str | None = None,
    rt_priority: int | None = None,
    service_timeout_s: float | None = None,
    imports: Sequence[str] = (),
    setup: Mapping[str, str] | None = None,
    log_dir: str | Path | None = None,
    append_logs: bool = False,
    env: Mapping[str, str] | None = None,
    ready_timeout_s: float | None = READY_TIMEOUT_S,
    wait_peers_s: float | None = WAIT_PEERS_S,
    log_level: str = "INFO",
    cwd: str | Path | None = None,
) -> Processes:
    """Start a ``redundancy component`` process per component; their ``Popen`` by name.

    Args:
        system_file: the system file every process reads.
        namespace: the topic namespace of the run (distinct runs on one domain need distinct
            namespaces).
        components: the names to start (default: every component of the file, in its order).
        transport: ``"dds"`` or ``"dds_timed"``.
        domain_id: DDS domain (default: the children's environment, else 0).
        duration_s: each process stops after this many seconds (default: when stopped).
        period_s: execution period of every process (default: the file's).
        params: parameter overrides by component name (``{"Planner": {"scenario": path}}``).
        shared_clock: pass ``--epoch`` = now, so that every clock reads seconds since the
            launch (stamps comparable across processes).
        epoch: the ``--epoch`` to pass instead of now (UNIX seconds): a component restarted
            later keeps the time base of the others.
        align: pass ``--align`` (with an epoch): the processes step in turn, in the file's
            execution order, each in its slot of the period.
        jitter: a :class:`~redundancy.rtc.jitter.JitterModel` text (``--jitter``) for every
            process (each component draws its own stream of the seed).
        rt_priority: ``--rt-priority`` for every process (real-time scheduling where permitted).
        slots: with ``align``, the slot of some components (``--slot``: a fraction of the
            period) instead of the uniform one.
        service_timeout_s: service-call time-out of every process.
        imports: modules registering component types (default in the children:
            ``redundancy.components``).
        setup: ``MODULE:FUNCTION`` by component name (``--setup``).
        log_dir: write each process's output to ``log_dir/NAME.log`` (default: inherit this
            process's stdout and stderr).
        append_logs: append to those files instead of replacing them (a restart).
        env: environment of the children (default: this one's). ``CYCLONEDDS_URI`` is set
            here first (:func:`~redundancy.rtc.dds.config.apply_default_config`) so they
            all share one configuration.
        ready_timeout_s: wait until every component is active (``None``: do not wait; the
            processes get no ready file then, watch their ``_state`` topics instead).
        wait_peers_s: each process waits up to this long for the peers of its connections
            before it activates its component (``--wait-peers``), so that the components
            start together, as soon as the last process is up (``None``: no waiting).
        log_level: the children's logging level.
        cwd: working directory of the children.

    Raises:
        LaunchError: a process exited or was not ready in time (the others are stopped).
    """
    from redundancy.rtc.dds.config import apply_default_config

    system_file = Path(system_file).resolve()
    names = list(components) if components is not None else _component_names(system_file)
    child_env = dict(os.environ if env is None else env)
    apply_default_config(child_env)
    child_env.setdefault("PYTHONUNBUFFERED", "1")
    if epoch is None and shared_clock:
        epoch = time.time()
    ready_dir = Path(tempfile.mkdtemp(prefix="redundancy-launch-"))
    log_path = Path(log_dir) if log_dir is not None else None
    if log_path is not None:
        log_path.mkdir(parents=True, exist_ok=True)
    processes: Processes = {}
    ready_files: dict[str, Path] = {}
    try:
        for name in names:
            if ready_timeout_s is not None:
                ready_files[name] = ready_dir / f"{name}.ready"
            command = component_command(
                system_file,
                name,
                namespace=namespace,
                transport=transport,
                domain_id=domain_id,
                duration_s=duration_s,
                period_s=period_s,
                params=(params or {}).get(name),
                epoch=epoch,
                align=align,
                slot=(slots or {}).get(name),
                jitter=jitter,
                rt_priority=rt_priority,
                service_timeout_s=service_timeout_s,
                imports=imports,
                setup=(setup or {}).get(name),
                ready_file=ready_files.get(name),
                wait_peers_s=wait_peers_s,
                log_level=log_level,
            )
            output: IO[bytes] | None = None
            if log_path is not None:
                output = (log_path / f"{name}.log").open("ab" if append_logs else "wb")
            try:
                processes[name] = subprocess.Popen(
                    command,
                    env=child_env,
                    cwd=cwd,
                    stdin=subprocess.DEVNULL,
                    stdout=output,
                    stderr=subprocess.STDOUT if output is not None else None,
                )
            finally:
                if output is not None:
                    output.close()
        if ready_timeout_s is not None:
            _wait_ready(processes, ready_files, ready_timeout_s, log_path)
    except BaseException:
        shutdown(processes, timeout_s=2.0)
        raise
    finally:
        for path in ready_files.values():
            path.unlink(missing_ok=True)
        with contextlib.suppress(OSError):
            ready_dir.rmdir()
    return processes


def _tail(log_path: Path | None, name: str, lines: int = 15) -> str:
    if log_path is None:
        return ""
    try:
        text = (log_path / f"{name}.log").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return ""
    tail = "\n".join(text.splitlines()[-lines:])
    return f"\n--- last lines of {log_path / f'{name}.log'} ---\n{tail}" if tail else ""


def _wait_ready(
    processes: Processes, ready_files: Mapping[str, Path], timeout_s: float, log: Path | None
) -> None:
    deadline = time.monotonic() + timeout_s
    waiting = dict(ready_files)
    while waiting:
        for name in list(waiting):
            code = processes[name].poll()
            if code is not None:
                raise LaunchError(
                    f"component {name} exited with status {code} before it was ready"
                    + _tail(log, name)
                )
            if waiting[name].exists():
                del waiting[name]
        if not waiting:
            return
        if time.monotonic() > deadline:
            names = ", ".join(waiting)
            raise LaunchError(f"not ready within {timeout_s:g} s: {names}")
        time.sleep(0.05)


def warm_up(component: Any) -> None:
    """A ``--setup`` function (:data:`WARM_UP`): check a valid value of every in-port that the
    port catalog knows (rotations identity, the rest 0), so that the compiled port check is
    loaded now (≈ 0.4 s from numba's cache in a fresh process) and not in the first cycle that
    receives data. The component itself is not touched."""
    import numpy as np

    from redundancy.components.ports import port_catalog
    from redundancy.model import load_robot
    from redundancy.model.ports import validate
    from redundancy.rtc import TimedDoubleSeq

    robot = getattr(component, "robot", None)  # the sample components' robot parameter
    catalog = port_catalog(load_robot(robot) if isinstance(robot, str) else None)
    try:
        ports = catalog.ports(type(component).__name__)
    except KeyError:
        try:
            ports = catalog.ports(component.name)
        except KeyError:
            return
    for name in component.in_ports:
        layout = ports.get(name)
        if layout is None:
            continue
        values = np.zeros(len(layout))
        for rows in layout.rotation_index:
            values[rows] = np.eye(3).reshape(9)
        validate(layout, TimedDoubleSeq(0.0, values))


@dataclass(frozen=True)
class ProcessStats:
    """What a ``redundancy component`` process reported when it stopped (its log's last
    line): ``steps``, ``overruns`` (steps that ended after the next one should have started)
    and ``worst_overrun_ms``; ``dropped_cycles``: cycles dropped after a stall to keep the
    shared time base; ``injected``: the events of ``--jitter`` by kind (empty without it);
    ``scheduling``: what ``--rt-priority`` obtained (empty without it)."""

    steps: int
    overruns: int
    worst_overrun_ms: float
    dropped_cycles: int = 0
    injected: dict[str, int] = field(default_factory=dict)
    scheduling: str = ""


def process_stats(log_dir: str | Path, names: Iterable[str]) -> dict[str, ProcessStats]:
    """The closing figures of each process whose ``log_dir/NAME.log`` has them (the last
    ``stopped …: N steps, M overruns (worst X ms)`` line; a restarted component's log holds
    the last process's)."""
    import json
    import re

    pattern = re.compile(
        r"stopped .*: (\d+) steps, (\d+) overruns \(worst ([0-9.]+) ms\)(?:, (\d+) cycles dropped)?"
    )
    jitter = re.compile(r"injected jitter events: (\{.*\})")
    scheduling = re.compile(r"redundancy.component: scheduling: (.*)$", re.MULTILINE)
    found: dict[str, ProcessStats] = {}
    for name in names:
        try:
            text = (Path(log_dir) / f"{name}.log").read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
        matches = pattern.findall(text)
        if matches:
            steps, overruns, worst, dropped = matches[-1]
            events = jitter.findall(text)
            injected = {str(k): int(v) for k, v in json.loads(events[-1]).items()} if events else {}
            got = scheduling.findall(text)
            found[name] = ProcessStats(
                int(steps),
                int(overruns),
                float(worst),
                int(dropped or 0),
                injected,
                got[-1].strip() if got else "",
            )
    return found


def pids(processes: Mapping[str, subprocess.Popen[bytes]]) -> dict[str, int]:
    """``{component: pid}`` (for ``summary.json``'s ``processes``)."""
    return {name: process.pid for name, process in processes.items()}


def shutdown(
    processes: Mapping[str, subprocess.Popen[bytes]], timeout_s: float = SHUTDOWN_GRACE_S
) -> dict[str, int]:
    """Stop every process still running (SIGTERM; SIGKILL after ``timeout_s``); their exit codes.

    A code of 0 is a clean stop; ``-9`` a process that had to be killed.
    """
    for process in processes.values():
        if process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                process.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + timeout_s
    codes: dict[str, int] = {}
    for name, process in processes.items():
        try:
            codes[name] = process.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            process.kill()
            codes[name] = process.wait()
    return codes


class Launch:
    """:func:`launch` on entry, :func:`shutdown` on exit (``codes`` then holds the exit codes).

    Takes the arguments of :func:`launch`, plus ``shutdown_timeout_s``.
    """

    def __init__(
        self,
        system_file: str | Path,
        namespace: str = "",
        *,
        shutdown_timeout_s: float = SHUTDOWN_GRACE_S,
        **options: Any,
    ) -> None:
        self.system_file = system_file
        self.namespace = namespace
        self.options = options
        self.shutdown_timeout_s = shutdown_timeout_s
        self.processes: Processes = {}
        self.codes: dict[str, int] = {}

    def __enter__(self) -> Processes:
        self.processes = launch(self.system_file, self.namespace, **self.options)
        return self.processes

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.codes = shutdown(self.processes, self.shutdown_timeout_s)
