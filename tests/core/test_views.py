"""The views without a memory owner (``redundancy._views``) the compiled cycle makes of its
workspace: the same elements as NumPy's slicing, writes reach the packed array, and none of
them ever reaches Python from a cycle (a view without an owner would outlive its memory)."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

import redundancy as rd
from redundancy._views import borrowed, unowned

from ..robots import ALL_ROBOTS, robot_named
from .loop import DT


@njit(cache=False)
def _view_and_write(pack: np.ndarray, offset: int) -> np.ndarray:
    v = borrowed(pack, offset, (2, 3))
    v[1, 2] = -1.0
    return v.copy()  # a copy: owned


@njit(cache=False)
def _unowned_sum_and_write(a: np.ndarray) -> float:
    u = unowned(a)
    u[0, 0] = 7.0
    return float(u.sum())


def _owns_its_memory(a: np.ndarray) -> bool:
    """Whether ``a`` or an array it is a view of owns the memory."""
    while not a.flags.owndata:
        if not isinstance(a.base, np.ndarray):
            return a.base is not None  # a buffer object keeps the memory alive
        a = a.base
    return True


def test_a_borrowed_view_is_the_slice_and_writes_through() -> None:
    pack = np.arange(12.0)
    expected = pack[3:9].reshape(2, 3).copy()
    expected[1, 2] = -1.0
    np.testing.assert_array_equal(_view_and_write(pack, 3), expected)
    assert pack[8] == -1.0 and pack[9] == 9.0  # the write reached the pack, nothing beyond it


def test_an_unowned_array_is_the_same_array() -> None:
    a = np.arange(6.0).reshape(3, 2)[::1]
    assert _unowned_sum_and_write(a) == 7.0 + 1.0 + 2.0 + 3.0 + 4.0 + 5.0
    assert a[0, 0] == 7.0


@njit(cache=False)
def _leak(pack: np.ndarray) -> np.ndarray:
    return borrowed(pack, 0, (2,))


def test_the_check_sees_a_view_without_an_owner() -> None:
    """The check below can fail: a borrowed view handed to Python has no owner."""
    pack = np.zeros(4)
    assert not _owns_its_memory(_leak(pack))
    assert _owns_its_memory(pack[1:3]) and _owns_its_memory(pack)


@pytest.mark.parametrize("name", ALL_ROBOTS)
def test_no_cycle_output_is_a_view_without_an_owner(name: str) -> None:
    robot = robot_named(name)
    core = rd.RedundancySolutionCore(robot=robot, period=DT)
    q = np.asarray(robot.home_port(), dtype=float)
    values = core.current_values(q)
    assert values is not None
    xyzr = np.asarray(values[0], dtype=float).copy()
    for k in range(5):
        xyzr[:3] += [2.0, -1.0, 0.5]
        out = core.execute(q, xyzr)
        assert out.error is None, out.error
        arrays = [out.q_ref_out, out.xyzR_out, out.redun_cur_out, out.status_out]
        for array in arrays:
            assert isinstance(array, np.ndarray) and _owns_its_memory(array), k
        assert out.q_ref_out is not None
        q = out.q_ref_out.copy()
