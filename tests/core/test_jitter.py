"""The core under jitter: q_cur_in late, repeated, skipped, from a loop whose delay changes
from cycle to cycle, or from a robot that stops following (reference continuity,
docs/algorithms.md §1.1)."""

from __future__ import annotations

import numpy as np
import pytest

import redundancy as rd

from .loop import DT, comfortable_pose, displaced, interpolate, pose_error, quintic

RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL
IDENTITY24 = np.r_[np.zeros(3), np.eye(3).ravel()].tolist() * 2
MOVE, SETTLE = 150, 100  # cycles


def jittered_delays(n: int, seed: int) -> np.ndarray:
    """How many commands back ``q_cur_in`` is at each cycle (1: the latest command, no delay):
    a loop of 2 cycles in which 10 % of the samples are late by 1–3 more, 2 % are lost (the
    previous one is seen again) and 2 % come twice — the delay changes, and a sample can be
    older than the one before it."""
    rng = np.random.default_rng(seed)
    delays = np.empty(n, dtype=int)
    previous = 2
    for k in range(n):
        u = rng.random()
        if u < 0.10:
            d = 2 + int(rng.integers(1, 4))
        elif u < 0.12:  # lost: the same sample as the cycle before, one cycle older now
            d = previous + 1
        elif u < 0.14:  # doubled: the newest sample is not there yet, the last one is
            d = max(previous, 3)
        else:
            d = 2
        delays[k] = min(d, 6, k + 1)
        previous = delays[k]
    return delays


def _scenario(
    function: int,
    type_: rd.RightLeft,
    implementation: str = "compiled",
    config: rd.CoreConfig | None = None,
) -> tuple[rd.RedundancySolutionCore, dict]:
    """A core in the motion function's mode and the start of its references."""
    core = rd.RedundancySolutionCore(period=DT, implementation=implementation, config=config)
    mode = {1: 0, 3: 0, 4: 1, 5: 2}[function]
    hold = function == 3
    assert core.select_mode(mode, type_, hold).ok
    q0 = comfortable_pose(core)
    first = core.execute(q0, IDENTITY24)
    assert first.xyzR_out is not None and first.redun_cur_out is not None
    start = np.asarray(first.xyzR_out).copy()
    start_redun = np.asarray(first.redun_cur_out).copy()
    assert core.select_mode(mode, type_, hold).ok  # latch again where the robot is
    arms = [0, 1] if type_ == DUAL else [int(type_)]
    goal = start.copy()
    if function in (1, 3, 5):
        for a in arms:
            dp = np.array([250.0, 0.0, 80.0]) if hold else np.array([80.0, 40.0, 60.0])
            goal[12 * a : 12 * a + 12] = displaced(
                start[12 * a : 12 * a + 12], dp, np.array([0.0, -10.0, 5.0])
            )
    goal_redun = start_redun.copy()
    if mode in (1, 2):
        r = core.robot
        goal_redun[r.redundant_index("vehicle_x")] += 100.0
        goal_redun[r.redundant_index("waist_ry")] += 8.0
        for a in arms:
            goal_redun[r.redundant_index(("right", "left")[a] + "_elbow")] += 15.0
    others = [a for a in (0, 1) if a not in arms]
    held = others if hold else (arms if mode == 1 else [])
    return core, {
        "q0": q0,
        "start": start,
        "goal": goal,
        "start_redun": start_redun,
        "goal_redun": goal_redun,
        "arms": arms,
        "held": held,
        "mode": mode,
    }


def _references(s: dict, k: int) -> tuple[np.ndarray, np.ndarray | None]:
    f = quintic((k + 1) / MOVE)
    xyzr = s["start"].copy()
    for a in s["arms"]:
        blk = slice(12 * a, 12 * a + 12)
        xyzr[blk] = interpolate(s["start"][blk], s["goal"][blk], f)
    redun = s["start_redun"] + f * (s["goal_redun"] - s["start_redun"])
    return xyzr, (redun if s["mode"] in (1, 2) else None)


def _run(core: rd.RedundancySolutionCore, s: dict, delays: np.ndarray | None) -> dict:
    """The closed loop (q_cur_in: the command ``delays[k]`` back, or the latest one); the
    commands and the current values reported at the configurations received."""
    commands = [s["q0"]]
    reported = []
    r = core.robot
    a = np.array(r.active)
    max_step = r.active_limits[2] * DT / r.to_si[a]
    for k in range(MOVE + SETTLE):
        d = 1 if delays is None else int(delays[k])
        measured = commands[max(0, len(commands) - d)]
        out = core.execute(measured, *_references(s, k))
        assert out.error is None and out.q_ref_out is not None and out.xyzR_out is not None
        q = np.asarray(out.q_ref_out)
        assert np.all(np.isfinite(q))
        step = np.abs(q[a] - commands[-1][a])  # against the previous command
        assert np.all(step <= max_step * (1 + 1e-9) + 1e-12), np.max(step / max_step)
        commands.append(q)
        reported.append((measured, np.asarray(out.xyzR_out).copy()))
    return {"commands": np.array(commands[1:]), "reported": reported}


CASES = [(3, RIGHT), (3, LEFT), (4, RIGHT), (4, DUAL), (1, DUAL), (5, LEFT)]


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
@pytest.mark.parametrize(("function", "type_"), CASES, ids=[f"[{f}]-{t.name}" for f, t in CASES])
def test_a_jittered_loop_commands_what_a_loop_without_delay_does(
    function: int, type_: rd.RightLeft, implementation: str
) -> None:
    """Whatever the delay of each sample, the core continues from its latest command: the
    commands are those of the loop without delay, so the held and kept hands stay within the
    spec's tolerances (0.5 mm moving, 0.1 mm / 0.01° at rest) at every configuration the robot
    passes through, and no command alternates, stalls or jumps."""
    plain_core, s = _scenario(function, type_)
    plain = _run(plain_core, s, None)
    jitter_core, s2 = _scenario(function, type_, implementation)
    delays = jittered_delays(MOVE + SETTLE, seed=function * 10 + int(type_))
    assert len(set(delays.tolist())) >= 4  # the delay really changes
    jittered = _run(jitter_core, s2, delays)
    np.testing.assert_allclose(jittered["commands"], plain["commands"], rtol=0, atol=1e-9)
    # the held hands at the configurations received (what the robot did), in O
    for a in s["held"]:
        start = s["start"][12 * a : 12 * a + 12]
        drift = [
            pose_error(xyzr[12 * a : 12 * a + 12], start)[0] for _, xyzr in jittered["reported"]
        ]
        assert max(drift) <= 0.5, max(drift)
        mm, deg = pose_error(jittered["reported"][-1][1][12 * a : 12 * a + 12], start)
        assert mm <= 0.1 and deg <= 0.01
    for a in s["arms"]:
        if function != 4:
            mm, deg = pose_error(
                jittered["reported"][-1][1][12 * a : 12 * a + 12], s["goal"][12 * a : 12 * a + 12]
            )
            assert mm <= 0.1 and deg <= 0.01, (mm, deg)
    # the values reported are those of the configuration received
    for measured, xyzr in jittered["reported"][::37]:
        values = jitter_core.current_values(measured)
        assert values is not None
        np.testing.assert_allclose(xyzr, values[0], atol=1e-6)


def test_solved_from_the_measurement_jitter_breaks_the_held_hand() -> None:
    """The same jittered loop solved from each q_cur_in (``follow_window_s = 0``): the commands
    are no longer those of the loop without delay, and the held hand drifts beyond 0.5 mm —
    what the tests above would catch."""
    plain_core, s = _scenario(4, RIGHT)
    plain = _run(plain_core, s, None)
    naive, s2 = _scenario(4, RIGHT, config=rd.CoreConfig(follow_window_s=0.0))
    jittered = _run(naive, s2, jittered_delays(MOVE + SETTLE, seed=41))
    assert np.abs(jittered["commands"] - plain["commands"]).max() > 0.1
    start = s["start"][:12]
    drift = max(pose_error(xyzr[:12], start)[0] for _, xyzr in jittered["reported"])
    assert drift > 0.5


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
def test_a_robot_that_stops_following_is_caught_up_with(implementation: str) -> None:
    """A robot blocked for 40 cycles (its measurement stands still) while the hand is driven:
    the core runs on from its commands only while the measurement lies within the range of
    the last commands, then solves from the measurement again; every command stays within the
    velocity limits against the previous one, and once the robot follows again the hand
    reaches its target."""
    core, s = _scenario(1, RIGHT, implementation)
    r = core.robot
    a = np.array(r.active)
    max_step = r.active_limits[2] * DT / r.to_si[a]
    commands = [s["q0"]]
    departed = []
    blocked = None
    for k in range(MOVE + SETTLE + 100):
        if 30 <= k < 70:
            blocked = commands[30] if blocked is None else blocked
            measured = blocked
        else:
            measured = commands[-2] if len(commands) > 1 else commands[-1]
        out = core.execute(measured, *_references(s, k))
        assert out.error is None and out.q_ref_out is not None
        q = np.asarray(out.q_ref_out)
        assert np.all(np.abs(q[a] - commands[-1][a]) <= max_step * (1 + 1e-9) + 1e-12)
        departed.append(core.departed)
        commands.append(q)
    assert not any(departed[1:30])  # the 2-cycle loop (after the first cycle, from q0)
    assert any(departed[30:70])  # blocked: the measurement left the recent commands
    assert not any(departed[-50:])
    final = core.execute(commands[-1], s["goal"])
    assert final.xyzR_out is not None
    mm, deg = pose_error(np.asarray(final.xyzR_out)[:12], s["goal"][:12])
    assert mm <= 0.1 and deg <= 0.01


@pytest.mark.parametrize("name", rd.shipped_robots())
def test_reference_continuity_holds_on_every_shipped_robot(name: str) -> None:
    """Both hands driven 60 mm up and 40 mm forward from ``home`` (mode 0, DUAL) on each
    shipped robot: under the jittered delays the commands are those of the loop without
    delay, every one within the velocity limits against the previous command."""
    robot = rd.load_robot(name)
    runs = []
    for delays in (None, jittered_delays(MOVE + SETTLE, seed=7)):
        core = rd.RedundancySolutionCore(period=DT, robot=robot)
        q0 = robot.home_port()
        first = core.execute(q0, IDENTITY24)
        assert first.xyzR_out is not None
        start = np.asarray(first.xyzR_out).copy()
        assert core.select_mode(0, DUAL, False).ok  # latch again where the robot is
        goal = start.copy()
        for a in (0, 1):
            goal[12 * a : 12 * a + 12] = displaced(
                start[12 * a : 12 * a + 12], np.array([40.0, 0.0, 60.0]), np.zeros(3)
            )
        none = np.zeros(robot.n_redundant)  # mode 0: no redundant-axis references
        s = {"q0": q0, "start": start, "goal": goal, "start_redun": none, "goal_redun": none}
        s |= {"arms": [0, 1], "mode": 0}
        runs.append(_run(core, s, delays))
    np.testing.assert_allclose(runs[1]["commands"], runs[0]["commands"], rtol=0, atol=1e-9)
    assert np.ptp(runs[0]["commands"], axis=0).max() > 1.0  # the robot really moved
