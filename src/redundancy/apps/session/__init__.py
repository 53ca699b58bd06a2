"""Sessions of the sample system: what the CLI, the viewer and the benchmarks run.

A session builds the sample system from its system file (the five components of spec §5 and
the connection table of §5.3), plays a scenario and writes its outputs:

* :mod:`.options` — :class:`RunOptions` (what to run) and :class:`RunResult` (what it produced);
  standard library only, so a command line can build them before anything heavy is imported;
* :mod:`.prepare` — the system file with the run's overrides, the robot, the scenario (checked
  for reach) and its initial state;
* :mod:`.report` — :class:`~.report.Report`, what every session shares: per-phase results,
  ``summary.json``, plots, the printed table;
* :mod:`.inprocess` — :class:`~.inprocess.InProcessSession`: every component in this process,
  stepped in simulated time as fast as the machine allows;
* :mod:`.distributed` — :class:`~.distributed.DistributedSession`: every component in its own
  process over DDS, in real time, observed from here; :mod:`.supervision` —
  :class:`~.supervision.DistributedRun`, the running processes as ``RunOptions.supervise`` sees
  them (kill, restart).

:func:`run_scenario` picks one from ``RunOptions.distributed``. ``redundancy run``
(:mod:`redundancy.apps.run`) is the command line over it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from redundancy.apps.session.options import (
    DEFAULT_RT_PRIORITY,
    SYSTEM_FILE,
    Echo,
    RunOptions,
    RunResult,
    SystemMismatchError,
)

if TYPE_CHECKING:
    from redundancy.apps.session.prepare import Prepared

__all__ = [
    "DEFAULT_RT_PRIORITY",
    "SYSTEM_FILE",
    "Echo",
    "RunOptions",
    "RunResult",
    "SystemMismatchError",
    "run_scenario",
]


def _echo(line: str) -> None:
    print(line, flush=True)


def run_scenario(options: RunOptions, echo: Echo = _echo) -> RunResult:
    """Build the sample system, play ``options.scenario`` and write the outputs (in-process,
    or with ``options.distributed`` every component in its own process).

    Returns the :class:`RunResult`; ``status`` 2 (nothing ran) for a bad scenario, robot or
    system file, whose problems are echoed; 1 when a distributed run could not start its
    processes or use DDS.
    """
    from redundancy.apps.session.prepare import prepare
    from redundancy.components.scenario import ScenarioError
    from redundancy.model import RobotFileError
    from redundancy.rtc import SystemFileError

    try:
        prepared = prepare(options)
        if options.distributed:
            return _run_distributed(options, prepared, echo)
        from redundancy.apps.session.inprocess import InProcessSession

        session = InProcessSession(options, prepared.scenario, prepared.description, echo)
    except (ScenarioError, SystemFileError, SystemMismatchError, RobotFileError) as error:
        echo(f"redundancy run: {error}")
        return RunResult({}, [], 2)
    return session.run()


def _run_distributed(options: RunOptions, prepared: Prepared, echo: Echo) -> RunResult:
    """The distributed run; a process that cannot be started, or DDS that cannot be used, is
    reported (exit status 1) instead of raised."""
    from redundancy.apps.distributed import LaunchError
    from redundancy.apps.session.distributed import DistributedSession
    from redundancy.rtc.dds import DdsUnavailable

    try:
        return DistributedSession(options, prepared.scenario, prepared.description, echo).run()
    except (LaunchError, DdsUnavailable) as error:
        echo(f"redundancy run --distributed: {error}")
        return RunResult({}, [], 1)
