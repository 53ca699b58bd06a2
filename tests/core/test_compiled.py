"""The compiled cycle against the reference cycle, in lockstep: both get the same inputs every
cycle (the reference's command fed back) and must command the same thing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redundancy as rd
from redundancy.rtc import TimedDoubleSeq

from ..robots import ALL_ROBOTS, robot_named
from .loop import DT, comfortable_pose, displaced

RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL
IDENTITY24 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] * 2
TOL = 1e-7  # port units (mm, degree)


def _pair() -> tuple[rd.RedundancySolutionCore, rd.RedundancySolutionCore]:
    return (
        rd.RedundancySolutionCore(period=DT, implementation="reference"),
        rd.RedundancySolutionCore(period=DT, implementation="compiled"),
    )


def _both(cores, method: str, *args):  # type: ignore[no-untyped-def]
    results = [getattr(c, method)(*args) for c in cores]
    assert results[0] == results[1]
    return results[0]


def _lockstep(cores, q, xyzr, redun, cycles: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    ref, fast = cores
    for _ in range(cycles):
        a = ref.execute(q, xyzr, redun)
        b = fast.execute(q, xyzr, redun)
        assert a.error is None and b.error is None, (a.error, b.error)
        for name in ("q_ref_out", "xyzR_out", "redun_cur_out"):
            np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=TOL, rtol=0)
        assert a.status_out[0] == b.status_out[0]
        assert abs(a.status_out[1] - b.status_out[1]) < 1e-6
        q = np.asarray(a.q_ref_out)
    return q


MODES = [(0, t, h) for t in (RIGHT, LEFT, DUAL) for h in (False, True)] + [
    (m, t, False) for m in (1, 2) for t in (RIGHT, LEFT, DUAL)
]


@pytest.mark.parametrize(("mode", "type_", "hold"), MODES)
def test_lockstep_every_mode(mode: int, type_: rd.RightLeft, hold: bool) -> None:
    cores = _pair()
    _both(cores, "select_mode", mode, type_, hold)
    q = comfortable_pose(cores[0])
    first = cores[0].execute(q, IDENTITY24)
    cores[1].execute(q, IDENTITY24)
    xyzr = np.asarray(first.xyzR_out).copy()
    redun = np.asarray(first.redun_cur_out).copy()
    xyzr[:12] = displaced(xyzr[:12], np.array([60.0, -30.0, 40.0]), np.array([0, -8.0, 5.0]))
    xyzr[12:] = displaced(xyzr[12:], np.array([40.0, 30.0, 20.0]), np.array([0, -5.0, 0]))
    redun += [50.0, -30.0, 4.0, 0.0, 5.0, 0.0, 10.0, -10.0]
    _lockstep(cores, q, xyzr, redun, 60)


def test_lockstep_with_limits_offsets_mask_and_frame() -> None:
    cores = _pair()
    q = comfortable_pose(cores[0])
    q[cores[0].robot.index("vehicle_theta")] = 30.0
    first = cores[0].execute(q, IDENTITY24)
    cores[1].execute(q, IDENTITY24)
    _both(cores, "reset_original_frame")
    redun = np.asarray(first.redun_cur_out)
    i = cores[0].robot.redundant_index("right_elbow")
    wide = cores[0].default_limits()
    psi = float(redun[i])
    limit = rd.RedundantLimit(
        **{**vars(wide), "right_elbow": rd.LimitValue(upper=psi + 1.0, lower=psi - 1.0)}
    )
    _both(cores, "set_redundant_axes_limit", limit)
    _both(cores, "select_redundancy", rd.RedundantAxesMask(left_elbow=False, vehicle_y=False))
    _both(
        cores,
        "set_control_point_offset",
        LEFT,
        [[1.0, 0, 0, 0], [0, 1.0, 0, 20.0], [0, 0, 1.0, 50.0]],
    )
    out = cores[0].execute(q, IDENTITY24)
    cores[1].execute(q, IDENTITY24)
    xyzr = np.asarray(out.xyzR_out).copy()
    xyzr[:12] = displaced(xyzr[:12], np.array([250.0, -100.0, 80.0]), np.array([0, 0, 25.0]))
    xyzr[12:] = displaced(xyzr[12:], np.array([-40.0, 60.0, 30.0]), np.zeros(3))
    _lockstep(cores, q, xyzr, None, 150)


@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    mode=st.sampled_from([0, 1, 2]),
    type_=st.sampled_from([RIGHT, LEFT, DUAL]),
    hold=st.booleans(),
)
def test_lockstep_random(seed: int, mode: int, type_: rd.RightLeft, hold: bool) -> None:
    rng = np.random.default_rng(seed)
    cores = _pair()
    _both(cores, "select_mode", mode, type_, hold)
    r = cores[0].robot
    lower, upper, _ = r.active_limits
    a = np.array(r.active)
    q = np.zeros(r.n_slots)
    q[a] = rng.uniform(np.maximum(lower, -2.0) / r.to_si[a], np.minimum(upper, 2.0) / r.to_si[a])
    first = cores[0].execute(q, IDENTITY24)
    cores[1].execute(q, IDENTITY24)
    xyzr = np.asarray(first.xyzR_out).copy()
    for arm in (0, 1):
        xyzr[12 * arm : 12 * arm + 12] = displaced(
            xyzr[12 * arm : 12 * arm + 12], rng.uniform(-100, 100, 3), rng.uniform(-20, 20, 3)
        )
    redun = np.asarray(first.redun_cur_out) + rng.uniform(-20, 20, 8)
    _lockstep(cores, q, xyzr, redun, 25)


def test_compiled_rejects_like_the_reference() -> None:
    cores = _pair()
    q = comfortable_pose(cores[0])
    bad_xyzr = list(IDENTITY24)
    bad_xyzr[4] = 0.5
    for core in cores:
        good = core.execute(q, IDENTITY24)
        out = core.execute(q, bad_xyzr)
        assert out.error is not None and "xyzR_in" in out.error and "orthonormal" in out.error
        np.testing.assert_array_equal(out.q_ref_out, good.q_ref_out)


@pytest.mark.parametrize("name", ALL_ROBOTS)
def test_strided_list_and_stamped_inputs_give_the_same_cycle(name: str) -> None:
    """The one-call fast path takes contiguous float arrays as they are; a strided array, a
    list or a stamped value are converted, and every form commands the same (every robot: the
    port lengths are the robot's)."""
    robot = robot_named(name)
    cores = [rd.RedundancySolutionCore(robot=robot, period=DT) for _ in range(3)]
    q = robot.home_port()
    values = cores[0].current_values(q)
    assert values is not None
    xyzr = np.asarray(values[0], dtype=float).copy()
    for c in cores:
        c.execute(q, xyzr)
    xyzr[:3] += [20.0, -10.0, 5.0]
    strided = np.empty((len(q), 2))
    strided[:, 0] = q
    outs = [
        cores[0].execute(np.asarray(q, dtype=float), xyzr),
        cores[1].execute(strided[:, 0], list(xyzr)),
        cores[2].execute(TimedDoubleSeq(0.0, q), TimedDoubleSeq(0.0, xyzr)),
    ]
    for out in outs:
        assert out.error is None
        np.testing.assert_array_equal(out.q_ref_out, outs[0].q_ref_out)
        np.testing.assert_array_equal(out.xyzR_out, outs[0].xyzR_out)
    bad = cores[0].execute(TimedDoubleSeq(float("nan"), q), xyzr)
    assert bad.error is not None  # a non-finite stamp is refused, the last command kept
