"""The distributed session (``redundancy run --distributed``): every component in its own process.

:class:`DistributedSession` starts one ``redundancy component`` process per component of the
system file (:func:`redundancy.apps.distributed.launch`: one DDS namespace per run, a shared time
base, each process activating once its peers are discovered), configured as the in-process run
configures its components (the scenario, the period, the simulator mode and the scenario's
initial configuration, passed as parameters). The processes run in real time, each on its own
execution context. This process only observes: before launching, it subscribes (fifo, nothing
dropped) to every out-port of the system file's connections and to the observer ports that no
connection names (the core's ``state_out``, the planner's ``phase_out``, the simulator's
``vehicle_out``), and then

* feeds every ``state_out`` sample to a :class:`~redundancy.apps.report.timeline.Timeline`,
  which gives the same per-phase figures as in-process (``docs/sample-system.md``);
* writes every sample it receives to ``log.mcap`` (stamped with its arrival time: the ROS 2
  type ``std_msgs/Float64MultiArray`` carries none);
* follows the planner's ``phase_out`` (progress bar; the run ends when it reports finished)
  and each component's lifecycle on its ``_state`` topic (a component in ERROR or a process
  that exits ends the run as failed);
* records the simulator's ``q_cur_out`` and ``vehicle_out`` and renders ``video.mp4`` from them
  once the processes have stopped (rendering would compete with them for the CPU).

``summary.json`` has ``transport: "dds"``, ``launch_s`` (from the launch to the core's first cycle;
``wall_s`` counts from that cycle), ``processes`` (component → pid of its process; of
the last one when it was restarted), ``namespace``, ``restarts``, ``process_stats`` (each
process's steps, overruns, cycles dropped after a stall and injected jitter events, from its log
``logs/NAME.log``), their sums ``overruns`` and ``dropped_cycles`` (what the run survived) and
``jitter`` (``--jitter``). The simulated time is the span of the core's clock, the shared time
base each process keeps through a stall by dropping the cycles it missed. The redundant-axis ranges
shown in the plots are those the scenario's ``setRedundantAxesLimit`` calls set, replayed on a
scratch core at the cycles the calls were served.

Tests and demonstrations reach into a running session through ``RunOptions.supervise``: it is
called after every poll with the :class:`DistributedRun`, which can :meth:`~DistributedRun.kill`
and :meth:`~DistributedRun.restart` a component's process.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from redundancy.apps.distributed import WARM_UP, launch, pids, process_stats, shutdown
from redundancy.apps.report.plots import LimitChange
from redundancy.apps.report.timeline import Timeline
from redundancy.apps.session.options import (
    PROGRESS_EVERY_S,
    STOP_MARGIN_S,
    Echo,
    RunOptions,
    RunResult,
    SystemMismatchError,
)
from redundancy.apps.session.prepare import initial_state
from redundancy.apps.session.report import (
    Report,
    jitter_summary,
    layouts_by_type,
    progress_bar,
    show_progress,
)
from redundancy.apps.session.supervision import DistributedRun
from redundancy.components.controller import SmartPalController
from redundancy.components.core_component import state_layout
from redundancy.components.names import ComponentType
from redundancy.components.ports import port_catalog
from redundancy.components.scenario_plan import Plan, compile_plan
from redundancy.core import CoreConfig, RedundancySolutionCore
from redundancy.model import DEFAULT_ROBOT, load_robot
from redundancy.rtc import ComponentState, ConnectorPolicy, InPort, LiveClock, SystemDescription
from redundancy.rtc.dds import STATE_CODES, STATE_PORT, DdsOptions, DdsTransport, monitor

if TYPE_CHECKING:
    pass

__all__ = ["DistributedRun", "DistributedSession"]

SAMPLE_SLOTS = {
    ComponentType.SIMULATOR: 0.0,
    ComponentType.CONTROLLER: 0.4,
    ComponentType.PLANNER: 0.5,
    ComponentType.TRAJECTORY: 0.6,
    ComponentType.CORE: 0.8,
}
"""Where in each period each process steps (a fraction of it), by component type: the file's
execution order, with 4 ms of a 10 ms period for each hop of the measurement (simulator →
controller → core) and 6 ms back to the controller (with uniform slots, 2 ms apart, the
controller found no new simulator sample 5 times in the 6 s short scenario, measured once on
this 2-core machine)."""
FIFO_LENGTH = 4096
"""Samples each observed port keeps until read: 40 s of a 10 ms period (the start of the
run, while :func:`launch` waits for the last process, is read afterwards)."""
POLL_S = 0.005
"""Longest wait for new data between two polls of the observer [s] (also the
resolution of the arrival stamps)."""
START_TIMEOUT_S = 60.0
"""Wall time allowed from the launch to the core's first cycle [s]."""
_ERROR_CODE = STATE_CODES[ComponentState.ERROR]


def _namespace() -> str:
    """A namespace of its own for each run (ROS 2 tokens: letters, digits, underscores)."""
    return f"run_{os.getpid()}_{time.time_ns() // 1_000_000 % 10**9}"


def _names_by_type(description: SystemDescription) -> dict[str, str]:
    names: dict[str, str] = {}
    for spec in description.components:
        if spec.type_name in names:
            raise SystemMismatchError(
                f"system {description.name!r}: the run needs exactly one {spec.type_name} "
                "component, found several"
            )
        names[spec.type_name] = spec.name
    for kind in (
        ComponentType.CORE,
        ComponentType.PLANNER,
        ComponentType.SIMULATOR,
        ComponentType.CONTROLLER,
        ComponentType.TRAJECTORY,
    ):
        if kind not in names:
            raise SystemMismatchError(
                f"system {description.name!r}: the run needs exactly one {kind} component, found 0"
            )
    return names


class DistributedSession(Report):
    """One distributed run (see the module documentation)."""

    def __init__(
        self,
        options: RunOptions,
        scenario: Any,
        description: SystemDescription,
        echo: Echo,
    ) -> None:
        self.options = options
        self.scenario = scenario
        self.description = description
        self.echo = echo
        self.wall_start = time.perf_counter()
        self.names = _names_by_type(description)
        self.period_s = float(description.period_s)
        self.transport = "dds"
        self.robot = load_robot(str(description.parameters.get("robot", DEFAULT_ROBOT)))
        self.xyzr_layout = port_catalog(self.robot).layout(ComponentType.CORE, "xyzR_out")
        self.core_config = CoreConfig()
        self.files: list[Path] = []
        self.notes: dict[str, Any] = {}
        self.plan: Plan = compile_plan(scenario, self.robot)
        self.namespace = options.namespace or _namespace()
        self.configs = {spec.name: dict(spec.config) for spec in description.components}
        self._set_initial_configuration()

    def _set_initial_configuration(self) -> None:
        """The scenario's initial configuration as parameters of the simulator and the
        controller (what the in-process run sets on their objects)."""
        controller = self.configs[self.names[ComponentType.CONTROLLER]]
        gripper = float(controller.get("gripper_deg", SmartPalController.gripper_deg.default))
        q_real, pose = initial_state(self.scenario, self.robot, gripper)
        simulator = self.configs[self.names[ComponentType.SIMULATOR]]
        simulator["initial_q"] = q_real
        simulator["initial_vehicle_pose"] = list(pose)
        controller["initial_vehicle_pose"] = list(pose)

    # ------------------------------------------------------------------ the run
    def run(self) -> RunResult:
        options = self.options
        out = options.out
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
        log_dir = out / "logs" if out is not None else Path(tempfile.mkdtemp(prefix="run-dds-"))
        epoch = time.time()
        dds = DdsOptions.from_env(namespace=self.namespace)
        transport = DdsTransport(LiveClock(lambda: time.time() - epoch), dds, local=())
        try:
            return self._run(transport, log_dir, epoch)
        finally:
            transport.close()

    def _observe(self, transport: DdsTransport) -> dict[str, InPort[Any]]:
        """Fifo in-ports of every connected out-port and of the observer ports that no
        connection names (those with a layout of their own: ``state_out``, ``phase_out``,
        ``vehicle_out``)."""
        types = {spec.name: spec.type_name for spec in self.description.components}
        return monitor(
            self.description,
            transport,
            extra=list(layouts_by_type(types, self.robot)),
            policy=ConnectorPolicy.fifo(FIFO_LENGTH),
        )

    def _run(self, transport: DdsTransport, log_dir: Path, epoch: float) -> RunResult:
        options, names = self.options, self.names
        ports = self._observe(transport)
        states = {
            name: transport.observe(f"{name}.{STATE_PORT}") for name in self.configs
        }  # newest only: the lifecycle
        core_state = ports[f"{names['RedundancySolutionCore']}.state_out"]
        phase_port = ports[f"{names['Planner']}.phase_out"]
        q_port = ports[f"{names['Simulator']}.q_cur_out"]
        vehicle_port = ports[f"{names['Simulator']}.vehicle_out"]
        timeline = Timeline(state_layout(self.robot), self.plan.phases)
        log = self._open_log(ports)
        state_file = log_dir / f"{names['RedundancySolutionCore']}.state.json"
        state_file.unlink(missing_ok=True)  # a new run starts from the defaults
        self.configs[names[ComponentType.CORE]]["state_file"] = str(state_file)
        launch_args: dict[str, Any] = {
            "system_file": options.system_file,
            "namespace": self.namespace,
            "period_s": self.period_s,
            "params": self.configs,
            "setup": dict.fromkeys(self.configs, WARM_UP),
            "log_dir": log_dir,
            "align": True,
            "slots": {self.names[kind]: fraction for kind, fraction in SAMPLE_SLOTS.items()},
            "jitter": options.jitter.to_text() if options.jitter is not None else None,
            "rt_priority": options.rt_priority or None,
        }
        total_s = float(self.scenario.total_duration_s)
        bar = progress_bar(options, self.scenario.name, total_s)
        vehicle: list[tuple[float, float, float]] = []
        vehicle_times: list[float] = []
        simulator_q: list[tuple[float, np.ndarray]] = []
        phase_value: list[float] | None = None
        failed: dict[str, str] = {}
        first_cycle: float | None = None
        wall_s = 0.0
        launched = time.perf_counter()
        processes = launch(epoch=epoch, **launch_args)
        session = DistributedRun(
            processes, names, timeline, simulator_q, epoch, launch_args=launch_args
        )
        self.echo(
            f"{len(processes)} processes on DDS namespace {self.namespace!r}: "
            + ", ".join(f"{name} ({p.pid})" for name, p in processes.items())
        )
        next_progress = 0.0

        def on_state(sample: Any) -> None:
            nonlocal first_cycle
            values = sample.value.data
            if first_cycle is None:  # when it ran (its clock is the shared one)
                started_ago = transport.clock.now - float(values[0])
                first_cycle = time.perf_counter() - max(0.0, started_ago)
            for info in timeline.add(values):
                if log is not None:
                    payload = {"index": len(timeline.phases) - 1, **dataclasses.asdict(info)}
                    log.event(names[ComponentType.PLANNER], "phase", payload, sample.received)

        def on_phase(sample: Any) -> None:
            nonlocal phase_value
            phase_value = list(sample.value.data)

        def on_vehicle(sample: Any) -> None:
            x, y, theta = sample.value.data
            vehicle.append((x * 1e-3, y * 1e-3, math.radians(theta)))
            vehicle_times.append(sample.received)

        def on_joints(sample: Any) -> None:
            simulator_q.append((sample.received, np.asarray(sample.value.data)))

        handlers = {
            core_state: on_state,
            phase_port: on_phase,
            vehicle_port: on_vehicle,
            q_port: on_joints,
        }
        try:
            while True:
                transport.wait(POLL_S)
                now = transport.clock.now
                for path, port in ports.items():
                    handler = handlers.get(port)
                    for sample in port.read_all():
                        if handler is not None:
                            handler(sample)
                        if log is not None:
                            log.write(path, sample.received, sample.value.data)
                if bar is not None and phase_value is not None and now >= next_progress:
                    next_progress = now + PROGRESS_EVERY_S
                    index = int(phase_value[0])
                    label = self.plan.phases[index].name if index >= 0 else "start-up"
                    show_progress(bar, phase_value[1], label)
                if options.supervise is not None:
                    session.planner = phase_value
                    options.supervise(session)
                failed = self._failures(session, states)
                finished = phase_value is not None and phase_value[2] == 1.0
                if failed or finished:
                    break
                if first_cycle is None and time.perf_counter() - launched > START_TIMEOUT_S:
                    failed = {ComponentType.CORE: "no cycle within the start time-out"}
                    break
                if (
                    first_cycle is not None
                    and time.perf_counter() - first_cycle
                    > total_s + 2 * STOP_MARGIN_S + session.outage_s
                ):
                    break  # the planner did not finish: reported below
        finally:
            if first_cycle is not None:
                wall_s = time.perf_counter() - first_cycle
            if bar is not None:
                bar.close()
            codes = shutdown(session.processes)
            if log is not None:
                log.close()
        for name, code in codes.items():
            if code not in (0, -15) and name not in failed:
                failed[name] = f"its process exited with status {code} (see {log_dir}/{name}.log)"
        launch_s = (first_cycle - launched) if first_cycle is not None else 0.0
        return self._finish(
            timeline,
            phase_value,
            failed,
            wall_s,
            launch_s,
            session,
            log,
            log_dir,
            (vehicle_times, vehicle, simulator_q),
        )

    def _failures(
        self, session: DistributedRun, states: Mapping[str, InPort[Any]]
    ) -> dict[str, str]:
        failed = {
            name: f"its process exited with status {code}"
            for name, code in session.exited().items()
        }
        for name, port in states.items():
            latest = port.latest
            if latest is not None and latest.value.data[0] == _ERROR_CODE and name not in failed:
                failed[name] = "in ERROR (see its log)"
        return failed

    # ------------------------------------------------------------------ results
    def _finish(
        self,
        timeline: Timeline,
        phase_value: list[float] | None,
        failed: dict[str, str],
        wall_s: float,
        launch_s: float,
        session: DistributedRun,
        log: Any,
        log_dir: Path,
        recorded: tuple[list[float], list[tuple[float, float, float]], list[Any]],
    ) -> RunResult:
        finished = phase_value is not None and phase_value[2] == 1.0
        rejected_calls = int(phase_value[4]) if phase_value is not None else 0
        total_s = float(self.scenario.total_duration_s)
        if not finished:
            self.notes["unfinished"] = (
                f"the planner did not finish within {total_s + 2 * STOP_MARGIN_S:.2f} s"
            )
        last = len(timeline.phases) - 1
        until = timeline.phase_end_s(last) if finished and last >= 0 else None
        data = timeline.run_data(until)
        results = self.evaluate(data, timeline.phases)
        every = timeline.time  # all the cycles received, over the run's whole wall time
        # the span of the core's clock (the shared time base, kept through stalls: cycles a
        # stall dropped count as time that passed)
        simulated_s = float(every[-1] - every[0]) + self.period_s if len(every) else 0.0
        stats = process_stats(log_dir, self.configs)
        simulator_mode = str(
            self.configs[self.names[ComponentType.SIMULATOR]].get("mode", "high_gain")
        )
        video = self._video(recorded, timeline, data.time[0] if len(data.time) else 0.0)
        summary = self.summary(
            results,
            simulated_s=simulated_s,
            wall_s=wall_s,
            startup_s=0.0,
            steps=len(every),
            failed=failed,
            finished=finished,
            rejected_calls=rejected_calls,
            simulator_mode=simulator_mode,
            stale_cycles=int((timeline.column("stale") != 0).sum()),
            log=log,
            video=video,
            extra={
                "processes": pids(session.processes),
                "launch_s": round(launch_s, 3),
                "namespace": self.namespace,
                "restarts": list(session.restarts),
                "process_stats": {name: dataclasses.asdict(s) for name, s in stats.items()},
                "overruns": sum(s.overruns for s in stats.values()),
                "dropped_cycles": sum(s.dropped_cycles for s in stats.values()),
                "jitter": jitter_summary(
                    self.options.jitter, {name: s.injected for name, s in stats.items()}
                ),
                "process_logs": str(log_dir),
            },
        )
        self.write(
            summary, data, results, self._limit_changes(timeline), self._vehicle(recorded, data)
        )
        rejected = (
            [f"{rejected_calls} service calls rejected: see {log_dir}/{self.names['Planner']}.log"]
            if rejected_calls
            else []
        )
        self.print_report(summary, results, failed, rejected)
        status = 0 if summary["passed"] and not failed else 1
        return RunResult(summary, results, status, self.files)

    def _limit_changes(self, timeline: Timeline) -> list[LimitChange]:
        """The ranges of the scenario's ``setRedundantAxesLimit`` calls, in force from the
        first cycle of their phase (a scratch core validates them as the real one did)."""
        scratch = RedundancySolutionCore(robot=self.robot)
        start = timeline.time[0] if timeline.rows else 0.0
        changes = [LimitChange(start, scratch.limits_by_axis)]
        for info, planned in zip(timeline.phases, self.plan.phases, strict=False):
            for call in planned.calls:
                getattr(scratch, call.operation)(*call.args)
            if scratch.limits_by_axis != changes[-1].limits:
                changes.append(LimitChange(info.start_s, scratch.limits_by_axis))
        return changes

    def _vehicle(
        self,
        recorded: tuple[list[float], list[tuple[float, float, float]], list[Any]],
        data: Any,
    ) -> np.ndarray:
        """The simulated vehicle pose at each core cycle (the newest sample received by then)."""
        times, poses, _ = recorded
        if not poses or not len(data.time):
            return np.zeros((0, 3))
        index = np.searchsorted(np.asarray(times), data.time, side="right") - 1
        rows: np.ndarray = np.asarray(poses, dtype=float)[np.clip(index, 0, len(poses) - 1)]
        return rows

    def _video(
        self,
        recorded: tuple[list[float], list[tuple[float, float, float]], list[Any]],
        timeline: Timeline,
        start: float,
    ) -> Any:
        out = self.options.out
        if out is None or not self.options.video:
            self.notes["video"] = "not requested"
            return None
        from redundancy.apps.report.video import replay_video

        times, poses, simulator_q = recorded
        n = min(len(poses), len(simulator_q))
        if n == 0:
            self.notes["video"] = "skipped: no simulator state was received"
            return None
        starts = [(info.start_s - start, info.name) for info in timeline.phases]

        def caption(now: float) -> str:
            names = [name for t, name in starts if t <= now + 1e-9]
            return f"t = {now:6.2f} s   {names[-1] if names else 'start-up'}"

        settings = self.video_settings()
        video = replay_video(
            out / "video.mp4",
            [t - start for t in times[:n]],
            [q for _, q in simulator_q[:n]],
            poses[:n],
            settings,
            caption,
        )
        if isinstance(video, str):
            self.echo(f"video skipped: {video}")
            self.notes["video"] = f"skipped: {video}"
            return None
        self.files.append(video.path)
        self.notes["video"] = f"{video.path.name}: {settings} (rendered after the run)"
        return video

    def _open_log(self, ports: Mapping[str, InPort[Any]]) -> Any:
        out = self.options.out
        if out is None or not self.options.log:
            return None
        from redundancy.apps.report.mcap_log import McapLog

        types = {spec.name: spec.type_name for spec in self.description.components}
        log = McapLog.of_ports(
            out / "log.mcap",
            list(ports),
            self.description,
            catalog=port_catalog(self.robot),
            metadata={
                **self.log_metadata(),
                "namespace": self.namespace,
                "stamps": "arrival time at the observer, seconds since the launch",
            },
            layouts=layouts_by_type(types, self.robot),
            namespace=self.namespace,
        )
        self.files.append(log.path)
        return log
