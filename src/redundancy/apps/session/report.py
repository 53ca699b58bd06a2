"""The report every session writes: per-phase results, ``summary.json``, plots and the table.

:class:`Report` is what the in-process and the distributed session share (and what a session of
one's own builds on); the helpers below are the observer's pieces both use (progress bar, the
layouts of the ports the catalog does not know, the jitter entry of the summary).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from redundancy.apps.session.options import Echo, RunOptions
from redundancy.components.names import ComponentType

if TYPE_CHECKING:
    from redundancy.apps.report.metrics import PhaseInfo, PhaseResult, RunData
    from redundancy.apps.report.plots import LimitChange
    from redundancy.rtc import Component
    from redundancy.rtc.jitter import JitterModel

__all__ = [
    "Report",
    "extra_layouts",
    "jitter_summary",
    "layouts_by_type",
    "progress_bar",
    "show_progress",
    "vehicle_array",
]


class Report:
    """What every session shares: evaluating the timeline, the summary, the plots, the table.

    A session (:class:`~.inprocess.InProcessSession`, :class:`~.distributed.DistributedSession`,
    or one of a user's) sets ``options``, ``scenario``, ``echo``, ``period_s``, ``transport``,
    ``robot``, ``xyzr_layout``, ``core_config``, ``files``, ``notes`` and ``wall_start``."""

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

    def evaluate(self, data: RunData, phases: list[PhaseInfo]) -> list[PhaseResult]:
        from redundancy.apps.report.metrics import Tolerances, cycle_errors, evaluate_phases

        self.tolerances = Tolerances.of_core(self.core_config)
        self.errors = cycle_errors(data, self.robot, self.xyzr_layout)
        return evaluate_phases(
            data, phases, self.robot, self.xyzr_layout, self.period_s, self.tolerances, self.errors
        )

    def summary(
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

    def write(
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

    def log_metadata(self) -> dict[str, str]:
        """The metadata every session writes into ``log.mcap``: the robot, its file, the
        scenario file, the control period [s] and the transport."""
        return {
            "robot": self.robot.name,
            "robot_file": str(self.robot.source),
            "scenario": str(self.scenario.file),
            "control_period_s": repr(self.period_s),
            "transport": self.transport,
        }

    def video_settings(self) -> Any:
        from redundancy.apps.report.video import VideoSettings

        if self.options.quick:
            return VideoSettings(320, 240, 15.0, shadows=False)
        return VideoSettings(480, 360, 20.0, shadows=False)

    def print_report(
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


def jitter_summary(
    model: JitterModel | None, events: Mapping[str, Mapping[str, int]]
) -> dict[str, Any] | None:
    """``summary.json``'s ``jitter``: the injected model and its events by component."""
    if model is None:
        return None
    return {"model": model.to_text(), "events": {k: dict(v) for k, v in events.items()}}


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
        RedundancySolutionCoreComponent: ComponentType.CORE,
        Planner: ComponentType.PLANNER,
        SimulatorComponent: ComponentType.SIMULATOR,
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
        if kind == ComponentType.CORE:
            layouts[f"{name}.state_out"] = state_layout(robot).layout
        elif kind == ComponentType.PLANNER:
            layouts[f"{name}.phase_out"] = PHASE_LAYOUT
        elif kind == ComponentType.SIMULATOR:
            layouts[f"{name}.vehicle_out"] = VEHICLE_LAYOUT
    return layouts


def vehicle_array(vehicle: list[tuple[float, float, float]]) -> Any:
    """The vehicle poses (x [m], y [m], θ [rad]) as an (n, 3) array."""
    import numpy as np

    return np.array(vehicle, dtype=float).reshape(-1, 3)
