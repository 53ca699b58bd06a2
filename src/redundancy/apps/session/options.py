"""What a run of the sample system is asked to do and what it produced.

Only the standard library is imported here (``redundancy --help`` stays fast): the CLI builds a
:class:`RunOptions` before anything heavy is loaded.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from redundancy.apps.report.metrics import PhaseResult
    from redundancy.apps.session.supervision import DistributedRun
    from redundancy.rtc import ExecutionContext, System
    from redundancy.rtc.jitter import JitterModel

__all__ = [
    "DEFAULT_RT_PRIORITY",
    "MAX_AGE_PERIODS",
    "PROGRESS_EVERY_S",
    "STOP_MARGIN_S",
    "SYSTEM_FILE",
    "Echo",
    "RunOptions",
    "RunResult",
    "SystemMismatchError",
]

SYSTEM_FILE = Path(__file__).resolve().parents[2] / "components" / "data" / "sample_system.yaml"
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
    """What :func:`~redundancy.apps.session.run_scenario` does.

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
            :class:`~redundancy.apps.session.supervision.DistributedRun` (tests: kill and restart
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


class SystemMismatchError(RuntimeError):
    """The system file lacks a component the run needs (or has two of one kind)."""
