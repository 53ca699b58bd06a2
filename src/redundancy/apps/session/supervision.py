"""A running distributed session as a supervisor sees it (``RunOptions.supervise``): the
processes, what has been received so far, and kill/restart of a component's process."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from redundancy.apps.distributed import launch

if TYPE_CHECKING:
    import subprocess

    from redundancy.apps.report.timeline import Timeline

__all__ = ["DistributedRun"]


@dataclass
class DistributedRun:
    """A running distributed session, as ``RunOptions.supervise`` sees it.

    Attributes:
        processes: the process of each component (by component name; replaced on restart).
        names: component name by type (``"Planner"`` → its name in the system file).
        timeline: the core's cycles received so far.
        simulator_q: the simulator's ``q_cur_out`` samples received so far: (arrival time on
            the shared clock [s], the 23 real joints [rad]).
        epoch: the launch's time base (UNIX seconds): every process's clock reads seconds since.
        planner: the newest ``phase_out`` value of the planner (phase index, scenario time
            [s], finished, calls, rejected calls; ``None`` before any).
        restarts: component names, once per restart.
        outage_s: wall time [s] from each :meth:`kill` to the end of its :meth:`restart` (the
            new process active), summed: the run waits that much longer for the planner.
    """

    processes: dict[str, subprocess.Popen[bytes]]
    names: dict[str, str]
    timeline: Timeline
    simulator_q: list[tuple[float, np.ndarray]]
    epoch: float
    launch_args: dict[str, Any]
    planner: list[float] | None = None
    restarts: list[str] = field(default_factory=list)
    outage_s: float = 0.0
    _expected_exits: set[str] = field(default_factory=set)
    _down_since: dict[str, float] = field(default_factory=dict)

    @property
    def now(self) -> float:
        """Seconds since :attr:`epoch` (the components' clocks)."""
        return time.time() - self.epoch

    def kill(self, name: str) -> None:
        """Kill the process of component ``name`` (SIGKILL: no clean stop, as a crash)."""
        process = self.processes[name]
        self._expected_exits.add(name)
        self._down_since.setdefault(name, time.perf_counter())
        process.kill()
        process.wait()

    def restart(self, name: str) -> None:
        """Start component ``name`` again in a new process (stopping the old one if it still
        runs), on the same namespace and time base; returns once it is active. The others are
        not touched."""
        began = time.perf_counter()
        old = self.processes[name]
        if old.poll() is None:
            self.kill(name)
        started = launch(components=[name], epoch=self.epoch, append_logs=True, **self.launch_args)
        self.processes[name] = started[name]
        self._expected_exits.discard(name)
        self.restarts.append(name)
        self.outage_s += time.perf_counter() - self._down_since.pop(name, began)

    def exited(self) -> dict[str, int]:
        """Processes that exited unexpectedly (not through :meth:`kill`): their exit codes."""
        return {
            name: code
            for name, process in self.processes.items()
            if (code := process.poll()) is not None and name not in self._expected_exits
        }
