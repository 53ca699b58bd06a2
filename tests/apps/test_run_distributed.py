"""``redundancy run --distributed``: five processes over DDS on loopback, against the in-process
run; a fault test that kills and restarts the trajectory module mid-run."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from redundancy.apps.session import RunOptions, RunResult, run_scenario
from redundancy.apps.session.distributed import DistributedRun
from redundancy.core import Mode, RightLeft

COMPONENTS = {
    "Simulator",
    "SmartPalController",
    "Planner",
    "TrajectoryCalculation",
    "RedundancySolutionCore",
}


def close(a: float | None, b: float | None, tolerance: float) -> bool:
    """Both absent, or both present and within ``tolerance``."""
    if a is None or b is None:
        return a is b
    return abs(a - b) <= tolerance


def quiet(line: str) -> None:
    """Swallow the run's printed table."""


@pytest.fixture(scope="module")
def default_runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunResult, RunResult, Path]:
    """The default scenario in-process and distributed (no video: rendering is tested below)."""
    inproc = run_scenario(
        RunOptions("default", out=None, video=False, progress=False, log=False, plots=False),
        quiet,
    )
    out = tmp_path_factory.mktemp("distributed-default")
    distributed = run_scenario(
        RunOptions("default", out=out, video=False, progress=False, distributed=True), quiet
    )
    return inproc, distributed, out


def test_the_distributed_default_scenario_gives_the_in_process_results(
    default_runs: tuple[RunResult, RunResult, Path],
) -> None:
    inproc, distributed, _ = default_runs
    tol = inproc.summary["tolerances"]
    assert inproc.summary["transport"] == "inproc"
    assert distributed.summary["transport"] == "dds"
    why = {p.name: p.failures for p in distributed.phases if not p.passed}
    assert distributed.status == 0, (distributed.summary.get("failed_components"), why)
    assert len(distributed.phases) == len(inproc.phases) == 14
    for mine, theirs in zip(distributed.phases, inproc.phases, strict=True):
        assert (mine.name, mine.function, mine.type, mine.mode) == (
            theirs.name,
            theirs.function,
            theirs.type,
            theirs.mode,
        )
        assert mine.passed == theirs.passed is True, mine.name
        assert mine.limit_violations == theirs.limit_violations == 0
        assert close(mine.max_tracking_error_mm, theirs.max_tracking_error_mm, tol["tracking_mm"])
        assert close(
            mine.max_tracking_error_deg, theirs.max_tracking_error_deg, tol["tracking_deg"]
        )
        assert close(mine.max_hold_drift_mm, theirs.max_hold_drift_mm, tol["hold_moving_mm"])
        # as long, within what real time adds: a phase starts with the core's first cycle
        # after its first call was served (the run's very first call also waits for the
        # request/reply path to settle), and a stall of a process on a loaded machine pauses
        # the scenario (stale inputs: everything holds) and lengthens the phase
        mine_s, theirs_s = mine.end_s - mine.start_s, theirs.end_s - theirs.start_s
        assert abs(mine_s - theirs_s) <= 0.3, mine.name


def test_the_distributed_summary_names_the_processes(
    default_runs: tuple[RunResult, RunResult, Path],
) -> None:
    out = default_runs[2]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["transport"] == "dds"
    processes = summary["processes"]
    assert set(processes) == COMPONENTS
    assert len(set(processes.values())) == 5 and os.getpid() not in processes.values()
    assert summary["planner_finished"] is True and summary["failed_components"] == {}
    assert summary["restarts"] == []
    # real time: the shared clock kept pace with the wall clock, however loaded the machine
    # (a process that stalls drops the cycles it missed instead of falling behind)
    assert 0.9 <= summary["realtime_factor"] <= 1.1
    assert set(summary["process_stats"]) == COMPONENTS
    stats = summary["process_stats"].values()
    assert summary["overruns"] == sum(s["overruns"] for s in stats)
    assert summary["dropped_cycles"] == sum(s["dropped_cycles"] for s in stats)
    assert summary["jitter"] is None
    for s in stats:  # real-time scheduling where the machine permits it, else said so
        assert s["scheduling"].startswith(("SCHED_FIFO priority 10", "nice -10", "normal"))
    for name in COMPONENTS:
        assert (out / "logs" / f"{name}.log").is_file()
    assert sorted(p.name for p in (out / "plots").glob("*.png"))


def test_the_distributed_log_has_every_port_of_every_process(
    default_runs: tuple[RunResult, RunResult, Path],
) -> None:
    _, distributed, out = default_runs
    with (out / "log.mcap").open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    namespace = distributed.summary["namespace"]  # ROS 2 names: /<namespace>/<component>/<port>
    prefix = f"/{namespace}/" if namespace else "/"
    assert all(c.topic.startswith(prefix) for c in summary.channels.values())
    topics = {c.topic.removeprefix(prefix) for c in summary.channels.values()}
    for topic in (
        "RedundancySolutionCore/q_ref_out",
        "RedundancySolutionCore/state_out",
        "TrajectoryCalculation/xyzR_ref_out",
        "Planner/phase_out",
        "Simulator/q_cur_out",
        "SmartPalController/q_cur_out",
    ):
        assert topic in topics
    stats = summary.statistics
    assert stats is not None
    by_topic = {
        summary.channels[cid].topic.removeprefix(prefix): count
        for cid, count in stats.channel_message_counts.items()
    }
    cycles = distributed.summary["steps"]
    assert by_topic["RedundancySolutionCore/state_out"] >= cycles
    assert by_topic["RedundancySolutionCore/q_ref_out"] >= 0.98 * cycles


# ------------------------------------------------------------------------------ the fault test
KILL_AT_S = 1.8
"""Scenario time of the kill: phase 2 of ``short`` is moving (1.5 s → 2.5 s)."""
OUTAGE_S = 1.0
INTERRUPTED = 1


class Saboteur:
    """Kills the process of ``victim`` at :data:`KILL_AT_S` of the scenario and restarts it
    :data:`OUTAGE_S` later; keeps the pids before, who was alive before the restart and the
    core's last state before the kill."""

    def __init__(self, victim: str) -> None:
        self.victim = victim
        self.run: DistributedRun | None = None
        self.killed_at: float | None = None
        self.restarted_at: float | None = None
        self.pids_before: dict[str, int] = {}
        self.alive_before_restart: dict[str, bool] = {}
        self.last_state: np.ndarray | None = None

    def __call__(self, run: DistributedRun) -> None:
        self.run = run
        if self.killed_at is None:
            if run.planner is not None and run.planner[1] >= KILL_AT_S and run.timeline.rows:
                self.pids_before = {name: p.pid for name, p in run.processes.items()}
                self.last_state = run.timeline.row(run.timeline.rows - 1).copy()
                run.kill(self.victim)
                self.killed_at = run.now
        elif self.restarted_at is None and run.now >= self.killed_at + OUTAGE_S:
            self.alive_before_restart = {
                name: p.poll() is None for name, p in run.processes.items()
            }
            run.restart(self.victim)
            self.restarted_at = run.now


@pytest.fixture(scope="module")
def fault_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunResult, Saboteur, Path]:
    out = tmp_path_factory.mktemp("distributed-fault")
    saboteur = Saboteur("TrajectoryCalculation")
    result = run_scenario(
        RunOptions(
            "short", out=out, quick=True, progress=False, distributed=True, supervise=saboteur
        ),
        quiet,
    )
    return result, saboteur, out


def test_killing_the_trajectory_crashes_no_other_process(
    fault_run: tuple[RunResult, Saboteur, Path],
) -> None:
    result, saboteur, _ = fault_run
    assert saboteur.killed_at is not None and saboteur.restarted_at is not None
    others = COMPONENTS - {"TrajectoryCalculation"}
    assert all(saboteur.alive_before_restart[name] for name in others)
    assert saboteur.alive_before_restart["TrajectoryCalculation"] is False
    processes = result.summary["processes"]
    for name in others:  # the same processes from start to end
        assert processes[name] == saboteur.pids_before[name]
    assert processes["TrajectoryCalculation"] != saboteur.pids_before["TrajectoryCalculation"]
    assert result.summary["restarts"] == ["TrajectoryCalculation"]
    assert result.summary["failed_components"] == {}
    assert result.summary["planner_finished"] is True


def _joints(saboteur: Saboteur) -> tuple[np.ndarray, np.ndarray]:
    assert saboteur.run is not None
    times = np.array([t for t, _ in saboteur.run.simulator_q])
    q = np.array([q for _, q in saboteur.run.simulator_q])
    return times, q


def test_the_robot_holds_still_while_the_trajectory_is_missing(
    fault_run: tuple[RunResult, Saboteur, Path],
) -> None:
    result, saboteur, _ = fault_run
    assert saboteur.killed_at is not None and saboteur.restarted_at is not None
    times, q = _joints(saboteur)
    # it was moving when the trajectory died …
    before = (times > saboteur.killed_at - 0.3) & (times < saboteur.killed_at)
    assert np.ptp(q[before], axis=0).max() > 1e-3
    # … and stands still once the core has seen its references go stale (max_age_s = 0.05 s)
    held = (times > saboteur.killed_at + 0.2) & (times < saboteur.restarted_at)
    assert held.sum() > 50
    assert np.ptp(q[held], axis=0).max() < 1e-9
    # the core held on stale inputs (the references) and said so in its state
    assert result.summary["stale_cycles"] > 50
    timeline = saboteur.run.timeline if saboteur.run is not None else None
    assert timeline is not None
    stale = timeline.column("stale")
    stale_times = timeline.time[stale != 0]
    assert stale_times.min() < saboteur.killed_at + 0.2
    assert (timeline.column("converged")[stale != 0] == 0).all()


def test_motion_resumes_within_a_second_of_the_restart(
    fault_run: tuple[RunResult, Saboteur, Path],
) -> None:
    result, saboteur, out = fault_run
    assert saboteur.restarted_at is not None
    times, q = _joints(saboteur)
    at_restart = q[np.searchsorted(times, saboteur.restarted_at) - 1]
    moved = times[(times > saboteur.restarted_at) & (np.abs(q - at_restart).max(axis=1) > 1e-4)]
    assert moved.size and moved[0] - saboteur.restarted_at < 1.0
    # the scenario went on: the phases before and after the outage pass; the interrupted one
    # replays its targets from where the robot stood (it may end too late for its final window)
    # and never violates a limit
    assert [p.passed for i, p in enumerate(result.phases) if i != INTERRUPTED] == [True] * 3
    assert result.phases[INTERRUPTED].limit_violations == 0
    assert result.summary["video"]["frames"] > 0 and (out / "video.mp4").stat().st_size > 0
    log = (out / "logs" / "Planner.log").read_text()
    assert "the trajectory's clock went back" in log


def test_a_process_that_cannot_start_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    import redundancy.apps.session.distributed as run_distributed
    from redundancy.apps.distributed import LaunchError

    def failing_launch(*args: object, **kwargs: object) -> None:
        raise LaunchError("Planner exited with status 2 while starting")

    monkeypatch.setattr(run_distributed, "launch", failing_launch)
    lines: list[str] = []
    result = run_scenario(
        RunOptions("short", out=None, video=False, progress=False, distributed=True),
        lines.append,
    )
    assert result.status == 1 and result.phases == []
    assert any("Planner exited with status 2" in line for line in lines)


# ------------------------------------------------------------------------------ the core restarted
@pytest.fixture(scope="module")
def core_fault_run(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[RunResult, Saboteur, Path]:
    out = tmp_path_factory.mktemp("distributed-core-fault")
    saboteur = Saboteur("RedundancySolutionCore")
    result = run_scenario(
        RunOptions(
            "short",
            out=out,
            video=False,
            plots=False,
            progress=False,
            distributed=True,
            supervise=saboteur,
        ),
        quiet,
    )
    return result, saboteur, out


def test_a_restarted_core_continues_where_the_old_one_was(
    core_fault_run: tuple[RunResult, Saboteur, Path],
) -> None:
    result, saboteur, out = core_fault_run
    assert saboteur.killed_at is not None and saboteur.restarted_at is not None
    assert saboteur.run is not None and saboteur.last_state is not None
    processes = result.summary["processes"]
    for name in COMPONENTS - {"RedundancySolutionCore"}:  # nobody else died
        assert processes[name] == saboteur.pids_before[name]
    assert result.summary["failed_components"] == {}
    # the robot stood still while the core was gone (the controller held the measured joints)
    times, q = _joints(saboteur)
    held = (times > saboteur.killed_at + 0.2) & (times < saboteur.restarted_at)
    assert held.sum() > 50 and np.ptp(q[held], axis=0).max() < 1e-9
    # the new core took up the saved service state (mode, type, HOLD, O) before its first
    # cycle, and counts the calls on from the old one's (the planner's calls that waited for
    # it during the outage may be served before that first cycle)
    last = saboteur.last_state
    header = saboteur.run.timeline.layout.header
    restored = [
        line
        for line in (out / "logs" / "RedundancySolutionCore.log").read_text().splitlines()
        if "restored the service state" in line
    ]
    assert len(restored) == 1
    mode, kind = Mode(int(last[header["mode"]])).name, RightLeft(int(last[header["type"]])).name
    hold = bool(last[header["hold_other_arm"]])
    frame = "(%.4f m, %.4f m, %.4f rad)" % (  # noqa: UP031 - the log's own format
        last[header["frame_x"]] * 1e-3,
        last[header["frame_y"]] * 1e-3,
        math.radians(last[header["frame_theta"]]),
    )
    assert f"mode {mode}, type {kind}, HOLD {hold}, O at {frame}" in restored[0]
    timeline = saboteur.run.timeline
    new_rows = np.flatnonzero(timeline.time > saboteur.killed_at)  # the new process's cycles
    assert timeline.row(int(new_rows[0]))[header["config_calls"]] >= last[header["config_calls"]]
    # and the robot moves again within a second of the restart
    at_restart = q[np.searchsorted(times, saboteur.restarted_at) - 1]
    moved = times[(times > saboteur.restarted_at) & (np.abs(q - at_restart).max(axis=1) > 1e-4)]
    assert moved.size and moved[0] - saboteur.restarted_at < 1.0
    assert result.summary["restarts"] == ["RedundancySolutionCore"]


# ------------------------------------------------------------------------------ injected jitter
def test_the_distributed_run_passes_under_injected_jitter(tmp_path: Path) -> None:
    """Every process with ``--jitter`` (late, lost, doubled and overrunning cycles, each
    process its own stream of the seed) on top of whatever the machine adds: every phase of
    the short scenario passes, and the summary counts what each process survived."""
    from redundancy.rtc import JitterModel

    model = JitterModel.parse("late=0.05:1-3,skip=0.02,double=0.02,overrun=0.005:1-5,seed=3")
    result = run_scenario(
        RunOptions(
            "short",
            out=tmp_path,
            video=False,
            plots=False,
            progress=False,
            distributed=True,
            jitter=model,
        ),
        quiet,
    )
    assert result.status == 0, result.summary.get("failed_components")
    assert [p.passed for p in result.phases] == [True] * 4
    assert all(p.limit_violations == 0 for p in result.phases)
    jitter = result.summary["jitter"]
    assert jitter["model"] == model.to_text()
    assert set(jitter["events"]) == COMPONENTS
    for name, events in jitter["events"].items():
        assert events["late"] > 0 and events["skip"] > 0 and events["double"] > 0, name
    assert result.summary["overruns"] >= 0 and result.summary["dropped_cycles"] >= 0
