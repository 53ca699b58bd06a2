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
``transport: "dds"`` and ``processes``).

This module is the command line only: the work is done by the session layer
(:mod:`redundancy.apps.session`: :func:`~redundancy.apps.session.run_scenario`, which the viewer
and the benchmarks use too). Only the standard library is imported at module level
(``redundancy --help`` stays fast).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from redundancy.apps.arguments import (
    add_namespace_option,
    add_period_option,
    add_robot_option,
    add_system_option,
)
from redundancy.apps.component import jitter_model  # stdlib-only at import, as this module
from redundancy.apps.session.options import DEFAULT_RT_PRIORITY, SYSTEM_FILE, RunOptions

__all__ = ["DESCRIPTION", "HELP", "NAME", "configure", "run"]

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
    add_robot_option(
        parser,
        None,
        "default: the system file's, smartpal5; on another robot than SmartPal5 the bundled "
        "scenario names are the scenario generated for it",
    )
    parser.add_argument("--no-video", action="store_true", help="do not render video.mp4")
    add_period_option(
        parser,
        None,
        "control period [s] of every component and the execution context "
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
    add_system_option(parser, SYSTEM_FILE)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--distributed",
        action="store_true",
        help="every component in its own process over DDS (loopback), in real time; "
        "writes the same outputs (summary.json transport: dds)",
    )
    add_namespace_option(
        parser,
        "with --distributed: the DDS namespace (default: a new one per run, printed); "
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
    from redundancy.apps.session import run_scenario

    return run_scenario(options).status
