"""``redundancy view [SCENARIO]``: the live 3-D viewer and operator panel in a web browser.

Starts the sample system (as ``redundancy run`` builds it) on a scenario, steps it in real
time and serves, with viser, a page that draws the robot from its URDF, the original frame O,
the control-point targets and current control points, the shoulder–elbow–wrist triangles with
the elbow angles, and an operator panel: the five service operations, teleoperation of the
hands (gizmos) and of the redundant axes (sliders), play / pause / restart, ``status_out`` and
a live plot of the tracking error. ``--core-only`` runs the core alone in a closed loop
instead; ``--replay DIR`` plays back the ``log.mcap`` of a ``redundancy run``;
``--distributed`` attaches to a sample system already running in other processes over DDS
(``redundancy run --distributed``) on ``--namespace NS``: readouts and service calls, no
teleoperation and no play / pause / restart.

The page binds 127.0.0.1 (this machine only) unless ``--host`` says otherwise: anyone who can
open it can command the robot. See ``docs/viewer.md``.

Only the standard library is imported at module level (``redundancy --help`` stays fast).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from redundancy.apps.arguments import (
    add_namespace_option,
    add_period_option,
    add_robot_option,
    positive_float,
    tcp_port,
)

if TYPE_CHECKING:
    from redundancy.apps.viewer import ViewerSession

__all__ = ["DESCRIPTION", "HELP", "NAME", "configure", "make_session", "run"]

NAME = "view"
HELP = "live 3-D viewer and operator panel in the browser (loopback only by default)"
DESCRIPTION = """\
Start the sample system on SCENARIO (a bundled scenario: default, short; or a scenario file)
in real time and serve a live viewer with an operator panel at http://127.0.0.1:PORT/:
the robot (URDF visuals), the original frame O, the control-point targets (xyzR_in) and
current control points (xyzR_out), the shoulder-elbow-wrist triangles with the elbow angles;
the service operations of toRedundancy (selectMode, selectRedundancy, setRedundantAxesLimit,
setControlPointOffset, resetOriginalFrame) with their replies; teleoperation of the hands
(drag the gizmos: they feed xyzR_in) and of the redundant axes (sliders: redun_ref_in);
play, pause and restart; status_out and a live plot of the tracking error.

--core-only: the core alone in a closed loop (no simulator, no components), with a built-in
hand motion. --replay DIR: play back DIR/log.mcap written by `redundancy run`.
--distributed: start nothing; attach to the sample system running in other processes over
DDS (`redundancy run --distributed`, `redundancy component ...`) on --namespace NS (default:
$REDUNDANCY_DDS_NAMESPACE, else none): the robot, status_out, the tracking plot and the
service operations (to the remote core); SCENARIO names the scenario it plays (phase names).
Teleoperation, the redundant-axis sliders and play/pause/restart are off in this mode.

Security: the page can command the robot and has no login. It binds 127.0.0.1 (this machine
only) unless --host names another interface. See docs/viewer.md. Stop with Ctrl-C."""


def configure(parser: argparse.ArgumentParser) -> None:
    """Options of ``redundancy view``."""
    parser.add_argument(
        "scenario",
        nargs="?",
        default="default",
        metavar="SCENARIO",
        help="bundled scenario (default, short) or a scenario file (default: default)",
    )
    add_robot_option(parser, None, "default: smartpal5")
    parser.add_argument(
        "--port", type=tcp_port, default=8080, metavar="N",
        help="TCP port of the page (default: 8080; the next free one if taken; 0: any free)",
    )  # fmt: skip
    parser.add_argument(
        "--host", default="127.0.0.1", metavar="H",
        help="interface to bind (default: 127.0.0.1, this machine only; another address "
        "exposes the operator panel to that network)",
    )  # fmt: skip
    parser.add_argument(
        "--no-browser", action="store_true", help="do not open a browser on the page"
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--core-only", action="store_true",
        help="the core alone in a closed loop with a built-in hand motion (no simulator)",
    )  # fmt: skip
    source.add_argument(
        "--replay", type=Path, default=None, metavar="DIR",
        help="play back DIR/log.mcap (or a .mcap file) written by `redundancy run`",
    )  # fmt: skip
    source.add_argument(
        "--distributed", action="store_true",
        help="attach to a sample system running in other processes over DDS "
        "(`redundancy run --distributed`); starts nothing",
    )  # fmt: skip
    add_namespace_option(
        parser,
        "with --distributed: the system's DDS namespace (default: $REDUNDANCY_DDS_NAMESPACE, "
        "else none)",
    )
    add_period_option(parser, None, "control period [s] (default: the system file's, 0.01)")
    parser.add_argument(
        "--paused", action="store_true", help="start paused (press Play on the page)"
    )
    parser.add_argument(
        "--run-for", type=positive_float, default=None, metavar="S",
        help="serve for S seconds of wall time, then exit (default: until Ctrl-C)",
    )  # fmt: skip


def make_session(args: argparse.Namespace) -> ViewerSession:
    """The session the options ask for (raises ``ScenarioError``, ``SystemFileError``,
    ``ReplayError``, ``RemoteError`` for bad inputs)."""
    from redundancy.apps.viewer import (
        CoreOnlySession,
        RemoteError,
        RemoteSystemSession,
        ReplaySession,
        SampleSystemSession,
    )
    from redundancy.model import load_robot

    distributed = getattr(args, "distributed", False)
    namespace = getattr(args, "namespace", None)
    robot_arg = getattr(args, "robot", None)
    robot = load_robot(robot_arg) if robot_arg is not None else None
    if namespace is not None and not distributed:
        raise RemoteError("--namespace needs --distributed")
    if distributed:
        return RemoteSystemSession(namespace, scenario=args.scenario, robot=robot_arg)
    playing = not args.paused
    if args.replay is not None:
        return ReplaySession(args.replay, robot=robot, playing=playing)
    if args.core_only:
        return CoreOnlySession(period_s=args.period or 0.01, playing=playing, robot=robot)
    return SampleSystemSession(
        args.scenario, period_s=args.period, playing=playing, robot=robot_arg
    )


def run(args: argparse.Namespace) -> int:
    """``redundancy view``: see :data:`DESCRIPTION`. Exit status 0, or 2 for bad inputs."""
    from redundancy.apps.viewer import RemoteError, ReplayError, Viewer, is_loopback
    from redundancy.components.scenario import ScenarioError
    from redundancy.model import RobotFileError
    from redundancy.rtc import SystemFileError

    try:
        session = make_session(args)
    except (ScenarioError, SystemFileError, ReplayError, RemoteError, RobotFileError) as error:
        print(f"redundancy view: {error}", file=sys.stderr)
        return 2
    try:
        viewer = Viewer(session, host=args.host, port=args.port)
    except OSError as error:
        session.close()
        print(f"redundancy view: cannot serve on {args.host}:{args.port}: {error}", file=sys.stderr)
        return 2
    with viewer:
        print(f"redundancy view: {session.title}", flush=True)
        print(f"redundancy view: open {viewer.url}  (Ctrl-C to stop)", flush=True)
        if not is_loopback(args.host):
            print(
                f"redundancy view: WARNING: bound to {args.host}: anyone who can reach this "
                "address can command the robot (no login)",
                file=sys.stderr,
                flush=True,
            )
        if not args.no_browser:
            import webbrowser

            webbrowser.open(viewer.url)
        deadline = None if args.run_for is None else time.monotonic() + args.run_for
        try:
            while deadline is None or time.monotonic() < deadline:
                time.sleep(
                    0.2 if deadline is None else max(0.0, min(0.2, deadline - time.monotonic()))
                )
        except KeyboardInterrupt:
            print("redundancy view: stopped", flush=True)
    return 0
