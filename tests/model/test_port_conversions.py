"""Port units ↔ SI at the boundary, hand poses, final targets and HgMatrix (spec Part B)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from redundancy.components.names import ComponentType as Component
from redundancy.components.ports import port_catalog
from redundancy.model.ports import (
    PortLayout,
    final_target_to_pose,
    from_si,
    hg_matrix_to_transform,
    pose_to_final_target,
    poses_from_port,
    to_si,
    transform_to_hg_matrix,
    transforms_to_xyzr,
    xyzr_to_transforms,
)
from redundancy.rtc import TimedDoubleSeq

CATALOG = port_catalog()
LAYOUTS = [layout for _, layout in CATALOG]
ALL_PORTS = [pytest.param(layout, id=f"{c}.{layout.port}") for c, layout in CATALOG]
XYZR = CATALOG[Component.CORE, "xyzR_in"]
FINAL = CATALOG[Component.TRAJECTORY, "xyzR_R_final_in"]
Q = CATALOG[Component.CORE, "q_cur_in"]

# port values: no subnormals (x·1e-3 of a subnormal loses digits), no overflow on ·1e3
port_value = st.floats(-1e9, 1e9, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-290)


def _port_values(layout: PortLayout) -> st.SearchStrategy[list[float]]:
    return st.lists(port_value, min_size=len(layout), max_size=len(layout))


@st.composite
def rotations(draw: st.DrawFn) -> npt.NDArray[np.float64]:
    """Uniform-ish random rotations from a normalised quaternion."""
    q = np.array(draw(st.lists(st.floats(-1, 1), min_size=4, max_size=4)))
    norm = float(np.linalg.norm(q))
    w, x, y, z = q / norm if norm > 1e-3 else (1.0, 0.0, 0.0, 0.0)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@st.composite
def transforms(draw: st.DrawFn) -> npt.NDArray[np.float64]:
    """4×4 rigid transforms, translation within ±5 m."""
    pose = np.eye(4)
    pose[:3, :3] = draw(rotations())
    pose[:3, 3] = draw(st.lists(st.floats(-5, 5), min_size=3, max_size=3))
    return pose


# ------------------------------------------------------------------------- to_si / from_si
@pytest.mark.parametrize("layout", ALL_PORTS)
def test_every_port_round_trips_through_si(layout: PortLayout) -> None:
    """200 values per port over 300 decades of magnitude, both signs, and zeros."""
    rng = np.random.default_rng(len(layout))
    batch = np.sign(rng.normal(size=(200, len(layout)))) * 10.0 ** rng.uniform(-280, 9, (200, 1))
    batch[0] = 0.0
    there_and_back = [from_si(layout, to_si(layout, TimedDoubleSeq(0.0, v))) for v in batch]
    back_and_there = [to_si(layout, from_si(layout, v)) for v in batch]
    np.testing.assert_allclose(there_and_back, batch, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(back_and_there, batch, rtol=1e-12, atol=0.0)


@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_any_port_round_trips_through_si(data: st.DataObject) -> None:
    layout = data.draw(st.sampled_from(LAYOUTS), label="layout")
    values = data.draw(_port_values(layout), label="values")
    back = from_si(layout, to_si(layout, values))
    np.testing.assert_allclose(back, values, rtol=1e-12, atol=0.0)


def test_to_si_scales_mm_and_degree() -> None:
    values = np.zeros(len(Q))
    values[Q.index("vehicle_x")] = 1000.0
    values[Q.index("vehicle_theta")] = 180.0
    values[Q.index("right_j4")] = 90.0
    si = to_si(Q, values)
    assert si[Q.index("vehicle_x")] == pytest.approx(1.0)
    assert si[Q.index("vehicle_theta")] == pytest.approx(math.pi)
    assert si[Q.index("right_j4")] == pytest.approx(math.pi / 2)
    status = CATALOG[Component.CORE, "status_out"]
    np.testing.assert_array_equal(to_si(status, [1.0, 0.25]), [1.0, 0.25])


def test_conversions_write_into_out_without_allocating() -> None:
    out = np.empty(len(Q))
    result = to_si(Q, np.full(len(Q), 90.0), out=out)
    assert result is out and out[Q.index("right_j1")] == pytest.approx(math.pi / 2)
    assert from_si(Q, out, out=out) is out
    assert out[Q.index("right_j1")] == pytest.approx(90.0)


def test_conversions_refuse_a_wrong_length() -> None:
    with pytest.raises(ValueError, match=r"q_cur_in: expected 23 values, got \(1,\)"):
        to_si(Q, [1.0])  # would silently broadcast otherwise
    with pytest.raises(ValueError, match="q_cur_in"):
        from_si(Q, np.zeros(24))


# ------------------------------------------------------------------------------ hand poses
@settings(max_examples=100, deadline=None)
@given(right=transforms(), left=transforms())
def test_xyzr_transforms_round_trip(
    right: npt.NDArray[np.float64], left: npt.NDArray[np.float64]
) -> None:
    values = transforms_to_xyzr(XYZR, right, left)
    assert values.shape == (24,)
    np.testing.assert_allclose(
        values[XYZR.indices(["right_x", "left_z"])],
        [right[0, 3] * 1e3, left[2, 3] * 1e3],
        rtol=1e-12,
        atol=1e-12,
    )
    back_right, back_left = xyzr_to_transforms(XYZR, TimedDoubleSeq(0.0, values))
    np.testing.assert_allclose(back_right, right, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back_left, left, rtol=0, atol=1e-12)
    again = transforms_to_xyzr(XYZR, back_right, back_left)
    np.testing.assert_allclose(again, values, rtol=1e-12, atol=1e-12)


def test_xyzr_rotation_is_row_major_and_position_in_mm() -> None:
    values = np.zeros(24)
    values[XYZR.indices(["right_x", "right_y", "right_z"])] = [100.0, 200.0, 300.0]
    values[XYZR.index("right_R00") : XYZR.index("right_R22") + 1] = np.arange(1, 10)
    values[XYZR.index("left_R00") : XYZR.index("left_R22") + 1] = np.eye(3).ravel()
    right, left = xyzr_to_transforms(XYZR, values)
    np.testing.assert_allclose(right[:3, 3], [0.1, 0.2, 0.3])
    assert right[0, 1] == 2.0 and right[1, 0] == 4.0 and right[2, 2] == 9.0  # row-major
    np.testing.assert_array_equal(right[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(left, np.eye(4))
    assert poses_from_port(XYZR, values).shape == (2, 4, 4)


def test_pose_helpers_refuse_ports_without_those_poses() -> None:
    with pytest.raises(ValueError, match="not two hands"):
        xyzr_to_transforms(FINAL, np.zeros(13))
    with pytest.raises(ValueError, match="not one"):
        final_target_to_pose(XYZR, np.zeros(24))


@settings(max_examples=100, deadline=None)
@given(pose=transforms(), time=st.floats(0.0, 100.0))
def test_final_target_round_trip(pose: npt.NDArray[np.float64], time: float) -> None:
    values = pose_to_final_target(FINAL, pose, time)
    assert values.shape == (13,) and values[FINAL.index("time")] == time
    np.testing.assert_allclose(values[:3], pose[:3, 3] * 1e3, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(values[3:12], pose[:3, :3].ravel(), rtol=0, atol=0)
    back, back_time = final_target_to_pose(FINAL, TimedDoubleSeq(1.0, values))
    np.testing.assert_allclose(back, pose, rtol=0, atol=1e-12)
    assert back_time == time


# ------------------------------------------------------------------------------- HgMatrix
@settings(max_examples=100, deadline=None)
@given(pose=transforms())
def test_hg_matrix_round_trip(pose: npt.NDArray[np.float64]) -> None:
    hg = transform_to_hg_matrix(pose)
    assert isinstance(hg, list) and len(hg) == 3 and all(len(row) == 4 for row in hg)
    assert all(type(v) is float for row in hg for v in row)
    np.testing.assert_allclose([row[3] for row in hg], pose[:3, 3] * 1e3, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(hg_matrix_to_transform(hg), pose, rtol=0, atol=1e-12)
    np.testing.assert_allclose(hg_matrix_to_transform(np.array(hg)), pose, rtol=0, atol=1e-12)


def test_hg_matrix_translation_is_millimetres() -> None:
    hg = [[1.0, 0.0, 0.0, 56.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -10.0]]
    transform = hg_matrix_to_transform(hg)
    np.testing.assert_allclose(transform[:3, 3], [0.056, 0.0, -0.01])
    np.testing.assert_array_equal(transform[3], [0, 0, 0, 1])
    with pytest.raises(ValueError, match=r"\(3, 4\)"):
        hg_matrix_to_transform(np.eye(4))
    with pytest.raises(ValueError, match=r"\(4, 4\)"):
        transform_to_hg_matrix(hg)
