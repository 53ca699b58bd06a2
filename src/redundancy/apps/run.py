"""``redundancy run [SCENARIO] --out DIR``: the sample system on a scenario, in one command.

Builds the sample system from its system file (``components/data/sample_system.yaml``: the five
components of spec §5 and the connection table of §5.3), plays the scenario (a bundled name,
``default`` or ``short``, or a path) in simulated time as fast as the machine allows until the
planner has finished, with a progress bar, and writes into DIR:

* ``summary.json`` — the run and one entry per phase: tracking error, hold drift, convergence,
  limit violations, passed (definitions in ``docs/sample-system.md``);
* ``log.mcap`` — every port value of every cycle, one channel per port;
* ``plots/`` — tracking errors, redundant axes against their ranges, condition number, joints
  against their limits, the vehicle's path;
* ``video.mp4`` — offscreen MuJoCo rendering of the whole run (skipped, with the reason, when
  no OpenGL context can be created).

A table of the phases is printed at the end. Exit status: 0 when every phase passed, 1 when a
phase failed or a component entered its error state, 2 for a bad scenario or system file.

``--robot NAME|FILE`` runs the system on another robot (a shipped name or a robot file; the
system file's ``robot`` parameter, default SmartPal5): the bundled scenario names then mean the
scenario generated for that robot (written to ``DIR/scenario.yaml``).

``--distributed`` runs every component in its own process over DDS instead (in real time; the
supervisor observes the ports and writes the same outputs, ``summary.json`` with
``transport: "dds"`` and ``processes``): :mod:`redundancy.apps.run_distributed`.

Only the standard library is imported at module level (``redundancy --help`` stays fast); the
work is done by :func:`run_scenario`, which the benchmarks call too.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from redundancy.apps.arguments import positive_float
from redundancy.apps.component import jitter_model  # stdlib-only at import, as this module

if TYPE_CHECKING:
    from redundancy.apps.report.metrics import PhaseInfo, PhaseResult, RunData
    from redundancy.apps.report.plots import LimitChange
    from redundancy.apps.report.timeline import Timeline
    from redundancy.apps.run_distributed import DistributedRun
    from redundancy.components.core_component import RedundancySolutionCoreComponent
    from redundancy.components.planner import Planner
    from redundancy.components.simulator import SimulatorComponent
    from redundancy.rtc import Component, ExecutionContext, System, SystemDescription
    from redundancy.rtc.jitter import JitterModel

__all__ = [
    "DESCRIPTION",
    "HELP",
    "NAME",
    "SYSTEM_FILE",
    "RunOptions",
    "RunResult",
    "SystemMismatchError",
    "configure",
    "run",
    "run_scenario",
]

NAME = "run"
HELP = "run the sample system on a scenario: summary, MCAP log, plots, video"
DESCRIPTION = """\
Run the sample system of the specification (planner → trajectory → redundancy core →
SmartPal5 controller → MuJoCo simulator, and back) on a scenario, in simulated time and as
fast as the machine allows, until the planner has played every phase. SCENARIO is a bundled
scenario (default, short) or the path of a scenario file.

Writes into DIR: summary.json (per phase: tracking error, hold drift, convergence, limit
violations, passed), log.mcap (every port value of every cycle: a rosbag2 file in MCAP
storage, ROS 2 topic names and std_msgs types; read by the rosbags library's AnyReader, see
docs/sample-system.md), plots/*.png and video.mp4 (offscreen MuJoCo rendering, MUJOCO_GL=egl).
Prints a table of the phases. Exit status 0 when every phase passed, 1 otherwise, 2 for a
bad scenario or system file. See docs/sample-system.md.

With --distributed every component runs in its own process ('redundancy component'), over DDS
on the loopback interface, in real time; this process observes their ports and writes the same
outputs (summary.json with transport "dds" and the processes' pids; the video is rendered
after the run). See docs/dds.md."""

SYSTEM_FILE = Path(__file__).resolve().parent.parent / "components" / "data" / "sample_system.yaml"
"""The bundled system file of the sample system."""

STOP_MARGIN_S = 5.0
"""Simulated time allowed beyond the scenario's duration before the run is stopped [s]."""
PROGRESS_EVERY_S = 0.25
"""Simulated time between two updates of the progress bar [s]."""
MAX_AGE_PERIODS = 5
"""With ``--period``, the components' staleness bound ``max_age_s`` is at least this many
periods (an input renewed every cycle is never stale)."""

Echo = Callable[[str], None]


DEFAULT_RT_PRIORITY = 10
"""SCHED_FIFO priority of a distributed run's processes (low among real-time priorities)."""


@dataclass(frozen=True)
class RunOptions:
    """What :func:`run_scenario` does.

    Attributes:
        scenario: a bundled scenario name (``"default"``, ``"short"``; on a robot other than
            SmartPal5 the scenario generated for it) or a file path.
        out: the output folder; ``None`` writes nothing (benchmarks).
        period_s: control period [s]; ``None``: the system file's (0.01 s).
        video: render ``video.mp4``.
        log: write ``log.mcap``.
        plots: write ``plots/``.
        quick: smaller video (320×240, 15 fps) and plots (72 dpi).
        simulator_mode: ``"high_gain"`` / ``"dynamic"``; ``None``: the system file's.
        system_file: the system file (default :data:`SYSTEM_FILE`).
        progress: show a progress bar (on stderr, when it is a terminal).
        setup: called with the built system and its execution context before the run starts
            (benchmarks and tests: extra step listeners, instrumentation; in-process only).
        distributed: every component in its own process over DDS (``--distributed``).
        namespace: the DDS namespace of a distributed run (default: a new one per run).
        jitter: seeded late, skipped, doubled and overrunning cycles injected into every
            component (in-process: the execution context; distributed: each process's), for
            tests and benchmarks of the system under load; ``None``: none.
        rt_priority: a distributed run's processes ask for real-time scheduling at this
            SCHED_FIFO priority (``redundancy component --rt-priority``; a nice value or normal
            scheduling where that is refused); 0: normal scheduling.
        robot: the robot (a shipped name or a robot file): the system file's ``robot``
            parameter; ``None``: the system file's (SmartPal5).
        supervise: called after every poll of a distributed run with the
            :class:`~redundancy.apps.run_distributed.DistributedRun` (tests: kill and restart
            processes, watch the ports).
    """

    scenario: str = "default"
    out: Path | None = None
    period_s: float | None = None
    video: bool = True
    log: bool = True
    plots: bool = True
    quick: bool = False
    simulator_mode: str | None = None
    system_file: Path = SYSTEM_FILE
    progress: bool = True
    setup: Callable[[System, ExecutionContext], None] | None = None
    distributed: bool = False
    namespace: str | None = None
    supervise: Callable[[DistributedRun], None] | None = None
    jitter: JitterModel | None = None
    rt_priority: int = DEFAULT_RT_PRIORITY
    robot: str | None = None


@dataclass
class RunResult:
    """What a run produced: the summary (as written to ``summary.json``), the phases, the
    exit status and the paths written."""

    summary: dict[str, Any]
    phases: list[PhaseResult]
    status: int
    files: list[Path] = field(default_factory=list)


# ================================================================================ the CLI


def configure(parser: argparse.ArgumentParser) -> None:
    """Options of ``redundancy run``."""
    parser.add_argument(
        "scenario",
        nargs="?",
        default=None,
        metavar="SCENARIO",
        help="bundled scenario (default, short) or a scenario file (default: default; "
        "with --quick: short)",
    )
    parser.add_argument(
        "--out", required=True, type=Path, metavar="DIR", help="output folder (created)"
    )
    parser.add_argument(
        "--robot",
        default=None,
        metavar="NAME|FILE",
        help="the robot: a shipped name (smartpal5, tiago_dual, pr2, tiago_pro) or a robot "
        "file (default: the system file's, smartpal5); on another robot than SmartPal5 the "
        "bundled scenario names are the scenario generated for it",
    )
    parser.add_argument("--no-video", action="store_true", help="do not render video.mp4")
    parser.add_argument(
        "--period",
        type=positive_float,
        default=None,
        metavar="S",
        help="control period [s] of every component and the execution context "
        "(default: the system file's, 0.01)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a fast run: the short scenario unless one is given, a 320×240 15 fps video, "
        "72 dpi plots",
    )
    parser.add_argument("--no-log", action="store_true", help="do not write log.mcap")
    parser.add_argument(
        "--simulator-mode",
        choices=("high_gain", "dynamic"),
        default=None,
        help="the simulator's mode (default: the system file's, high_gain)",
    )
    parser.add_argument(
        "--system",
        type=Path,
        default=SYSTEM_FILE,
        metavar="FILE",
        help="system file (default: the bundled sample_system.yaml)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--distributed",
        action="store_true",
        help="every component in its own process over DDS (loopback), in real time; "
        "writes the same outputs (summary.json transport: dds)",
    )
    parser.add_argument(
        "--namespace",
        default=None,
        metavar="NS",
        help="with --distributed: the DDS namespace (default: a new one per run, printed); "
        "'redundancy view --distributed --namespace NS' attaches to it",
    )
    parser.add_argument(
        "--rt-priority",
        type=int,
        default=DEFAULT_RT_PRIORITY,
        metavar="N",
        help="with --distributed: the processes ask for real-time scheduling (SCHED_FIFO "
        f"priority N; a nice value or normal scheduling where refused); 0: normal "
        f"(default: {DEFAULT_RT_PRIORITY})",
    )
    parser.add_argument(
        "--jitter",
        type=jitter_model,
        default=None,
        metavar="SPEC",
        help="inject seeded late, skipped, doubled and overrunning cycles into every "
        "component (a loaded machine on purpose), e.g. "
        "'late=0.1:1-3,skip=0.02,double=0.02,seed=1'; the summary counts them",
    )


def run(args: argparse.Namespace) -> int:
    """``redundancy run``: see :data:`DESCRIPTION`."""
    scenario = (
        args.scenario if args.scenario is not None else ("short" if args.quick else "default")
    )
    options = RunOptions(
        scenario=scenario,
        robot=args.robot,
        out=args.out,
        period_s=args.period,
        video=not args.no_video,
        log=not args.no_log,
        quick=args.quick,
        simulator_mode=args.simulator_mode,
        system_file=args.system,
        progress=not args.no_progress,
        distributed=args.distributed,
        namespace=args.namespace,
        jitter=args.jitter,
        rt_priority=args.rt_priority,
    )
    if args.namespace is not None:
        if not args.distributed:
            print("redundancy run: --namespace needs --distributed", file=sys.stderr)
            return 2
        from redundancy.rtc.dds.naming import normalize_namespace

        try:
            normalize_namespace(args.namespace)
        except ValueError as error:
            print(f"redundancy run: --namespace: {error}", file=sys.stderr)
            return 2
    return run_scenario(options).status


# ============================================================================ the run
def _echo(line: str) -> None:
    print(line, flush=True)


def run_scenario(options: RunOptions, echo: Echo = _echo) -> RunResult:
    """Build the sample system, play ``options.scenario`` and write the outputs.

    Returns the :class:`RunResult`; ``status`` 2 (nothing ran) for a bad scenario or system
    file, whose problems are echoed.
    """
    import redundancy.components  # noqa: F401  (registers the component types; sets MUJOCO_GL)
    from redundancy.components.scenario import ScenarioError, load_scenario, scenario_path
    from redundancy.components.scenario_reach import check_reach
    from redundancy.model import DEFAULT_ROBOT, RobotFileError, load_robot
    from redundancy.rtc import SystemFileError, read_system_file

    try:
        given = {"robot": robot_spec(options.robot)} if options.robot is not None else None
        description = read_system_file(options.system_file, given)
        robot = load_robot(str(description.parameters.get("robot", DEFAULT_ROBOT)))
        scenario = load_scenario(options.scenario, robot)
        check_reach(scenario)  # every phase's targets within reach (solve_ik), else exit 2
        generated = scenario.file.startswith("<")
        path = Path(options.scenario) if generated else scenario_path(options.scenario)
        description = _with_overrides(description, options, path)
        if generated and options.out is not None:  # what the planner plays, for the user
            options.out.mkdir(parents=True, exist_ok=True)
            from redundancy.components.scenario_generate import generate_scenario

            (options.out / "scenario.yaml").write_text(
                generate_scenario(robot, options.scenario), encoding="utf-8"
            )
        if options.distributed:
            return _run_distributed(options, scenario, description, echo)
        session = _Session(options, scenario, description, echo)
    except (ScenarioError, SystemFileError, SystemMismatchError, RobotFileError) as error:
        echo(f"redundancy run: {error}")
        return RunResult({}, [], 2)
    return session.run()


def robot_spec(text: str) -> str:
    """A ``--robot`` value as every process reads it: a shipped name as it is, a robot file as
    an absolute path (the distributed processes may run elsewhere)."""
    from redundancy.model import shipped_robots

    if text in shipped_robots():
        return text
    return str(Path(text).resolve())


def _run_distributed(
    options: RunOptions, scenario: Any, description: SystemDescription, echo: Echo
) -> RunResult:
    """The distributed run; a process that cannot be started, or DDS that cannot be used, is
    reported (exit status 1) instead of raised."""
    from redundancy.apps.distributed import LaunchError
    from redundancy.apps.run_distributed import DistributedSession
    from redundancy.rtc.dds import DdsUnavailable

    try:
        return DistributedSession(options, scenario, description, echo).run()
    except (LaunchError, DdsUnavailable) as error:
        echo(f"redundancy run --distributed: {error}")
        return RunResult({}, [], 1)


def jitter_summary(
    model: JitterModel | None, events: Mapping[str, Mapping[str, int]]
) -> dict[str, Any] | None:
    """``summary.json``'s ``jitter``: the injected model and its events by component."""
    if model is None:
        return None
    return {"model": model.to_text(), "events": {k: dict(v) for k, v in events.items()}}


class SystemMismatchError(RuntimeError):
    """The system file lacks a component the run needs (or has two of one kind)."""


def initial_state(
    scenario: Any, robot: Any, gripper_deg: float
) -> tuple[list[float], tuple[float, float, float]]:
    """The scenario's initial virtual configuration (port units) through the controller's
    virtual → real map (``controller_model.JointMap``): the simulator's ``initial_q`` (23 real
    joints [rad], the gripper at the controller's ``gripper_deg``) and the vehicle pose (x [m],
    y [m], θ [rad]) that the simulator and the controller's odometry start from."""
    import numpy as np

    from redundancy.components.controller_model import JointMap, drive_of

    q_virtual = np.asarray(scenario.initial_q(), dtype=float) * robot.to_si
    joint_map = JointMap(robot, drive_of(robot))
    q_real = joint_map.real_of(q_virtual, np.zeros(robot.n_real))
    if robot.gripper_slot is not None:  # the controller's target
        q_real[robot.gripper_slot] = math.radians(gripper_deg)
    pose = [float(v) for v in q_virtual[joint_map.vehicle]] or [0.0, 0.0, 0.0]  # fixed: 0
    return [float(v) for v in q_real], (pose[0], pose[1], pose[2])


def _with_overrides(
    description: SystemDescription, options: RunOptions, scenario: Path
) -> SystemDescription:
    """The system file's description with the run's period, scenario and simulator mode (and,
    with a period, a staleness bound ``max_age_s`` of at least :data:`MAX_AGE_PERIODS`
    periods)."""
    from redundancy.rtc import default_registry

    components = []
    for spec in description.components:
        config = dict(spec.config)
        parameters = (
            default_registry.get(spec.type_name).parameters()
            if spec.type_name in default_registry
            else {}
        )
        if options.period_s is not None and "period_s" in parameters:
            config["period_s"] = options.period_s
        if options.period_s is not None and "max_age_s" in parameters:
            bound = MAX_AGE_PERIODS * options.period_s
            default = float(parameters["max_age_s"].default)
            config["max_age_s"] = max(float(config.get("max_age_s", default)), bound)
        if spec.type_name == "Planner":
            config["scenario"] = str(scenario)
        if spec.type_name == "Simulator" and options.simulator_mode is not None:
            config["mode"] = options.simulator_mode
        components.append(dataclasses.replace(spec, config=config))
    period = options.period_s if options.period_s is not None else description.period_s
    return dataclasses.replace(description, components=tuple(components), period_s=period)


def _one(system: System, kind: type[Any]) -> Any:
    found = [c for c in system.components if isinstance(c, kind)]
    if len(found) != 1:
        raise SystemMismatchError(
            f"system {system.name!r}: the run needs exactly one {kind.__name__} component, "
            f"found {len(found)}"
        )
    return found[0]


class _Report:
    """What both runs share: evaluating the timeline, the summary, the plots, the table.

    Subclasses set ``options``, ``scenario``, ``echo``, ``period_s``, ``transport``, ``robot``,
    ``xyzr_layout``, ``core_config``, ``files``, ``notes`` and ``wall_start``."""

    options: RunOptions
    scenario: Any
    echo: Echo
    period_s: float
    transport: str
    robot: Any
    xyzr_layout: Any
    core_config: Any
    files: list[Path]
    notes: dict[str, Any]
    wall_start: float

    def _evaluate(self, data: RunData, phases: list[PhaseInfo]) -> list[PhaseResult]:
        from redundancy.apps.report.metrics import Tolerances, cycle_errors, evaluate_phases

        self.tolerances = Tolerances.of_core(self.core_config)
        self.errors = cycle_errors(data, self.robot, self.xyzr_layout)
        return evaluate_phases(
            data, phases, self.robot, self.xyzr_layout, self.period_s, self.tolerances, self.errors
        )

    def _summary(
        self,
        results: list[PhaseResult],
        *,
        simulated_s: float,
        wall_s: float,
        startup_s: float,
        steps: int,
        failed: dict[str, str],
        finished: bool,
        rejected_calls: int,
        simulator_mode: str,
        stale_cycles: int,
        log: Any,
        video: Any,
        extra: dict[str, Any] | None = None,
    ) -> dict[str, Any]:
        from redundancy.apps.report.summary import build_summary

        fields: dict[str, Any] = {
            "robot": self.robot.name,
            "robot_file": str(self.robot.source),
            "scenario": self.scenario.name,
            "scenario_file": str(self.scenario.file),
            "simulator_mode": simulator_mode,
            "steps": steps,
            "planner_finished": finished,
            "rejected_service_calls": rejected_calls,
            "stale_cycles": stale_cycles,
            "log": (
                {"file": log.path.name, "messages": log.messages, "channels": len(log.topics)}
                if log is not None
                else None
            ),
            "video": (
                {"file": video.path.name, "frames": video.frames, "settings": repr(video.settings)}
                if video is not None
                else None
            ),
            "notes": self.notes,
            "failed_components": failed,
            **(extra or {}),
        }
        summary = build_summary(
            transport=self.transport,
            period_s=self.period_s,
            simulated_s=simulated_s,
            wall_s=wall_s,
            startup_s=startup_s,
            phases=results,
            tolerances=self.tolerances,
            extra=fields,
        )
        if failed or not finished or rejected_calls:
            summary["passed"] = False
        return summary

    def _write(
        self,
        summary: dict[str, Any],
        data: RunData,
        results: list[PhaseResult],
        limit_changes: list[LimitChange],
        vehicle: Any,
    ) -> None:
        """``summary.json`` and the plots (nothing without ``options.out``)."""
        out = self.options.out
        if out is None:
            return
        from redundancy.apps.report.summary import write_summary

        write_summary(out / "summary.json", summary)
        self.files.insert(0, out / "summary.json")
        if self.options.plots and len(data.time):
            from redundancy.apps.report.plots import write_plots

            self.files += write_plots(
                out / "plots",
                data,
                self.errors,
                results,
                self.robot,
                self.xyzr_layout,
                self.tolerances,
                limit_changes,
                vehicle,
                dpi=72 if self.options.quick else 100,
            )
        summary["wall_total_s"] = round(time.perf_counter() - self.wall_start, 3)
        write_summary(out / "summary.json", summary)

    def _video_settings(self) -> Any:
        from redundancy.apps.report.video import VideoSettings

        if self.options.quick:
            return VideoSettings(320, 240, 15.0, shadows=False)
        return VideoSettings(480, 360, 20.0, shadows=False)

    def _report(
        self,
        summary: dict[str, Any],
        results: list[PhaseResult],
        failed: dict[str, str],
        rejected: list[str],
    ) -> None:
        from redundancy.apps.report.summary import phase_table

        echo = self.echo
        echo("")
        for line in phase_table(results):
            echo(line)
        echo("")
        rtf = summary.get("realtime_factor")
        echo(
            f"{summary['robot']}, {summary['scenario']}: {summary['simulated_s']:.2f} s "
            "simulated in "
            f"{summary['wall_s']:.2f} s ({rtf}× real time) at a {self.period_s * 1e3:g} ms "
            f"period, {sum(r.passed for r in results)}/{len(results)} phases passed"
        )
        for name, message in failed.items():
            echo(f"component {name} failed: {message}")
        for key, note in self.notes.items():
            if key != "video":
                echo(f"note: {note}")
        for line in rejected:
            echo(line)
        if self.options.out is not None:
            echo(
                f"wrote {', '.join(str(p) for p in self.files[:3])}"
                + (" …" if len(self.files) > 3 else "")
            )
            echo(f"outputs in {self.options.out}")


class _Session(_Report):
    """One in-process run: the system, its observers and the outputs (see
    :func:`run_scenario`)."""

    def __init__(self, options: RunOptions, scenario: Any, description: Any, echo: Echo) -> None:
        from redundancy.components.controller import SmartPalController
        from redundancy.components.core_component import RedundancySolutionCoreComponent
        from redundancy.components.planner import Planner
        from redundancy.components.simulator import SimulatorComponent
        from redundancy.rtc import System

        self.options = options
        self.scenario = scenario
        self.echo = echo
        self.wall_start = time.perf_counter()
        self.system = System.from_description(description)
        self.period_s = float(description.period_s)
        self.transport = self.system.transport.name
        self.core: RedundancySolutionCoreComponent = _one(
            self.system, RedundancySolutionCoreComponent
        )
        self.planner: Planner = _one(self.system, Planner)
        self.simulator: SimulatorComponent = _one(self.system, SimulatorComponent)
        self.controller: SmartPalController = _one(self.system, SmartPalController)
        self.robot = self.simulator.description
        self.xyzr_layout = self.core.layouts["xyzR_out"]
        self.core_config = self.core.core.config
        self._set_initial_configuration()
        self.files: list[Path] = []
        self.notes: dict[str, Any] = {}

    # ------------------------------------------------------------------ start-up
    def _set_initial_configuration(self) -> None:
        """The scenario's initial virtual configuration, through the controller's virtual →
        real map, on the simulator; the controller's odometry starts at its vehicle pose."""
        q_real, pose = initial_state(self.scenario, self.robot, self.controller.gripper_deg)
        self.simulator.set_initial_state(q_real, pose)
        self.controller.configure({"initial_vehicle_pose": list(pose)})

    # ------------------------------------------------------------------ the run
    def run(self) -> RunResult:
        from redundancy.apps.report.plots import LimitChange
        from redundancy.apps.report.timeline import Timeline

        options = self.options
        out = options.out
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
        context = self.system.stepped(self.period_s)
        context.set_jitter(options.jitter)
        plan = self.planner.plan
        assert plan is not None, "the planner compiles its scenario in on_initialize"
        timeline = Timeline(self.core.state_layout, plan.phases)
        vehicle: list[tuple[float, float, float]] = []
        limit_changes: list[LimitChange] = [LimitChange(0.0, self.core.core.limits_by_axis)]
        log = self._open_log(out)
        if log is not None:
            context.add_step_listener(log)
        video = self._open_video(out)
        self._watch(context, timeline, vehicle, limit_changes, log)
        total_s = float(self.scenario.total_duration_s)
        bar = self._progress(context, total_s)
        if options.setup is not None:
            options.setup(self.system, context)
        context.activate()
        failed = self._failed_components()
        wall = time.perf_counter()
        startup_s = 0.0
        try:
            if not failed:
                context.step()  # the first cycle: one-off costs (first allocations)
                startup_s = time.perf_counter() - wall
                if not self._failed_components():
                    context.run(total_s + STOP_MARGIN_S - self.period_s)
        finally:
            wall_s = time.perf_counter() - wall
            if bar is not None:
                bar.close()
            if any(c.state.name == "ACTIVE" for c in self.system.components):
                context.deactivate()
            if log is not None:
                log.close()
            if video is not None:
                video.close()
        simulated_s = context.steps * self.period_s
        failed = failed or self._failed_components()
        if not self.planner.finished:
            self.notes["unfinished"] = (
                f"the planner did not finish within {total_s + STOP_MARGIN_S:.2f} s "
                "of simulated time"
            )
        data = timeline.run_data()
        results = self._evaluate(data, timeline.phases)
        summary = self._summary(
            results,
            simulated_s=simulated_s,
            wall_s=wall_s,
            startup_s=startup_s,
            steps=context.steps,
            failed=failed,
            finished=self.planner.finished,
            rejected_calls=len(self.planner.rejected),
            simulator_mode=self.simulator.mode,
            stale_cycles=int((timeline.column("stale") != 0).sum()),
            log=log,
            video=video,
            extra={"jitter": jitter_summary(options.jitter, context.jitter_counts())},
        )
        self._write(summary, data, results, limit_changes, _vehicle_array(vehicle))
        rejected = [
            f"rejected service call in phase {call.phase}: {call.call} ({call.comment})"
            for call in self.planner.rejected
        ]
        self._report(summary, results, failed, rejected)
        status = 0 if summary["passed"] and not failed else 1
        return RunResult(summary, results, status, self.files)

    def _failed_components(self) -> dict[str, str]:
        return {
            c.name: (c.last_error.message if c.last_error else "in ERROR")
            for c in self.system.components
            if c.state.name == "ERROR" or c.error_count
        }

    # ------------------------------------------------------------------ observers
    def _watch(
        self,
        context: Any,
        timeline: Timeline,
        vehicle: list[tuple[float, float, float]],
        limit_changes: list[LimitChange],
        log: Any,
    ) -> None:
        """A step listener: the core's cycle into the timeline (phase starts into the log),
        the vehicle, range changes; stop when finished or failed."""
        from redundancy.apps.report.plots import LimitChange
        from redundancy.rtc import ConnectorPolicy, InPort, TimedDoubleSeq, connect

        planner, core, components = self.planner, self.core.core, self.system.components
        simulator = self.simulator
        # every cycle of the core, also when it runs more than once in a step (jitter)
        state = InPort("state_observer", TimedDoubleSeq, "run", ConnectorPolicy.fifo(256))
        connect(self.core.state_out, state)

        def watch(now: float) -> None:
            for sample in state.read_all():
                for info in timeline.add(sample.value.data):
                    if log is not None:
                        index = len(timeline.phases) - 1
                        payload = {"index": index, **dataclasses.asdict(info)}
                        log.event(planner.name, "phase", payload, now)
            vehicle.append(simulator.vehicle_pose)
            if core.limits_by_axis != limit_changes[-1].limits:
                limit_changes.append(LimitChange(now, core.limits_by_axis))
            if planner.finished or any(c.state.name == "ERROR" for c in components):
                context.stop()

        context.add_step_listener(watch)

    def _open_log(self, out: Path | None) -> Any:
        if out is None or not self.options.log:
            return None
        from redundancy.apps.report.mcap_log import McapLog
        from redundancy.model.ports import port_catalog

        log = McapLog(
            out / "log.mcap",
            self.system,
            metadata={
                "robot": self.robot.name,
                "robot_file": str(self.robot.source),
                "scenario": str(self.scenario.file),
                "control_period_s": repr(self.period_s),
                "transport": self.transport,
            },
            catalog=port_catalog(self.robot),
            layouts=extra_layouts(self.system.components, self.robot),
        )
        self.files.append(log.path)
        return log

    def _open_video(self, out: Path | None) -> Any:
        if out is None or not self.options.video:
            self.notes["video"] = "not requested"
            return None
        from redundancy.apps.report.video import open_video

        settings = self._video_settings()
        planner = self.planner

        def caption(now: float) -> str:
            phase = planner.phase
            return f"t = {now:6.2f} s   {phase.name if phase is not None else 'start-up'}"

        video = open_video(out / "video.mp4", self.simulator.engine, settings, caption)
        if isinstance(video, str):
            self.echo(f"video skipped: {video}")
            self.notes["video"] = f"skipped: {video}"
            return None
        self.simulator.add_step_hook(video)
        self.files.append(video.path)
        self.notes["video"] = f"{video.path.name}: {settings}"
        return video

    def _progress(self, context: Any, total_s: float) -> Any:
        bar = progress_bar(self.options, self.scenario.name, total_s)
        if bar is None:
            return None
        every = max(1, round(PROGRESS_EVERY_S / self.period_s))
        planner = self.planner

        def update(now: float) -> None:
            if context.steps % every:
                return
            phase = planner.phase
            show_progress(bar, now, phase.name if phase is not None else "start-up")

        context.add_step_listener(update)
        return bar


def progress_bar(options: RunOptions, name: str, total_s: float) -> Any:
    """A tqdm bar of simulated seconds on stderr (``None`` without ``options.progress``)."""
    if not options.progress:
        return None
    from tqdm import tqdm  # type: ignore[import-untyped]

    return tqdm(
        total=round(total_s, 2),
        unit="s",
        desc=name,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} s "
        "simulated [{elapsed}<{remaining}] {postfix}",
        file=sys.stderr,
        disable=None,
        leave=False,
    )


def show_progress(bar: Any, now: float, phase: str) -> None:
    """Move ``bar`` to simulated time ``now`` [s], showing ``phase``."""
    bar.n = min(round(now, 2), bar.total)
    bar.set_postfix_str(phase, refresh=False)
    bar.refresh()


def extra_layouts(components: Sequence[Component], robot: Any = None) -> dict[str, Any]:
    """Layouts of the ports that the catalog does not know (``state_out``, ``phase_out``,
    ``vehicle_out``), by ``'Component.port'``, for the log's ``fields``."""
    from redundancy.components.core_component import RedundancySolutionCoreComponent
    from redundancy.components.planner import Planner
    from redundancy.components.simulator import SimulatorComponent

    kinds = {
        RedundancySolutionCoreComponent: "RedundancySolutionCore",
        Planner: "Planner",
        SimulatorComponent: "Simulator",
    }
    types = {c.name: kind for c in components for cls, kind in kinds.items() if isinstance(c, cls)}
    return layouts_by_type(types, robot)


def layouts_by_type(types: Mapping[str, str], robot: Any = None) -> dict[str, Any]:
    """:func:`extra_layouts` for components given as name → registered type name
    (``"RedundancySolutionCore"``, ``"Planner"``, ``"Simulator"``; others have none)."""
    from redundancy.components.core_component import state_layout
    from redundancy.components.planner import PHASE_LAYOUT
    from redundancy.components.simulator import VEHICLE_LAYOUT

    layouts: dict[str, Any] = {}
    for name, kind in types.items():
        if kind == "RedundancySolutionCore":
            layouts[f"{name}.state_out"] = state_layout(robot).layout
        elif kind == "Planner":
            layouts[f"{name}.phase_out"] = PHASE_LAYOUT
        elif kind == "Simulator":
            layouts[f"{name}.vehicle_out"] = VEHICLE_LAYOUT
    return layouts


def _vehicle_array(vehicle: list[tuple[float, float, float]]) -> Any:
    import numpy as np

    return np.array(vehicle, dtype=float).reshape(-1, 3)
