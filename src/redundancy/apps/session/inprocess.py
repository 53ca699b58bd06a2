"""The in-process session: every component of the sample system in this process, stepped in
simulated time as fast as the machine allows."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from redundancy.apps.session.options import (
    PROGRESS_EVERY_S,
    STOP_MARGIN_S,
    Echo,
    RunOptions,
    RunResult,
)
from redundancy.apps.session.prepare import initial_state, one_component
from redundancy.apps.session.report import (
    Report,
    extra_layouts,
    jitter_summary,
    progress_bar,
    show_progress,
    vehicle_array,
)

if TYPE_CHECKING:
    from redundancy.apps.report.plots import LimitChange
    from redundancy.apps.report.timeline import Timeline
    from redundancy.components.core_component import RedundancySolutionCoreComponent
    from redundancy.components.planner import Planner
    from redundancy.components.simulator import SimulatorComponent

__all__ = ["InProcessSession"]


class InProcessSession(Report):
    """One in-process run: the system, its observers and the outputs (see
    :func:`~redundancy.apps.session.run_scenario`)."""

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
        self.core: RedundancySolutionCoreComponent = one_component(
            self.system, RedundancySolutionCoreComponent
        )
        self.planner: Planner = one_component(self.system, Planner)
        self.simulator: SimulatorComponent = one_component(self.system, SimulatorComponent)
        self.controller: SmartPalController = one_component(self.system, SmartPalController)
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
        results = self.evaluate(data, timeline.phases)
        summary = self.summary(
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
        self.write(summary, data, results, limit_changes, vehicle_array(vehicle))
        rejected = [
            f"rejected service call in phase {call.phase}: {call.call} ({call.comment})"
            for call in self.planner.rejected
        ]
        self.print_report(summary, results, failed, rejected)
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
        from redundancy.components.ports import port_catalog

        log = McapLog(
            out / "log.mcap",
            self.system,
            metadata=self.log_metadata(),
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

        settings = self.video_settings()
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
