"""Rejection of bad port values and non-rigid HgMatrix arguments, with reasons (spec Part B)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from redundancy.components.names import ComponentType as Component
from redundancy.components.ports import port_catalog
from redundancy.model import load_robot
from redundancy.model.ports import (
    PortLayout,
    Rejection,
    RejectionKind,
    validate,
    validate_hg_matrix,
)
from redundancy.rtc import TimedDoubleSeq

CATALOG = port_catalog()
NAMED = [(f"{component}.{layout.port}", layout) for component, layout in CATALOG]
ALL_PORTS = [pytest.param(layout, id=name) for name, layout in NAMED]
POSE_PORTS = [pytest.param(layout, id=name) for name, layout in NAMED if layout.poses]
# one port of each kind: virtual joints, real joints (q, dq, ddq), hand poses, redundant axes,
# status, final hand target, final axis targets, trigger
KINDS = {
    "virtual": CATALOG[Component.CORE, "q_cur_in"],
    "real": CATALOG[Component.CONTROLLER, "q_cur_in"],
    "real_velocity": CATALOG[Component.SIMULATOR, "dq_ref_in"],
    "hands": CATALOG[Component.CORE, "xyzR_in"],
    "redundant": CATALOG[Component.CORE, "redun_ref_in"],
    "status": CATALOG[Component.CORE, "status_out"],
    "final_hand": CATALOG[Component.TRAJECTORY, "xyzR_L_final_in"],
    "final_vehicle": CATALOG[Component.TRAJECTORY, "odv_final_in"],
    "final_elbow": CATALOG[Component.PLANNER, "plan_relbow_out"],
    "trigger": CATALOG[Component.PLANNER, "flag_arm_in"],
}


def good_values(layout: PortLayout) -> npt.NDArray[np.float64]:
    """A valid value: small numbers (within the plausible ranges), identity rotations."""
    values = np.clip(np.linspace(-10.0, 10.0, len(layout)), layout.lower, layout.upper)
    for rows in layout.rotation_index:
        values[rows] = np.eye(3).ravel()
    return values


def rejected(layout: PortLayout, values: Any, kind: RejectionKind) -> Rejection:
    found = validate(layout, values)
    assert found is not None, f"{layout.port}: {values!r} was accepted"
    assert found.kind is kind, found.message
    assert found.port == layout.port and str(found) == found.message
    assert f"port {layout.port}" in found.message
    return found


@pytest.mark.parametrize("layout", ALL_PORTS)
def test_good_values_pass(layout: PortLayout) -> None:
    values = good_values(layout)
    assert validate(layout, values) is None
    assert validate(layout, values.tolist()) is None
    assert validate(layout, TimedDoubleSeq(3.0, values)) is None


@pytest.mark.parametrize("layout", ALL_PORTS)
@pytest.mark.parametrize("delta", [-1, +1])
def test_wrong_length_says_expected_and_got(layout: PortLayout, delta: int) -> None:
    values = np.zeros(len(layout) + delta)
    found = rejected(layout, TimedDoubleSeq(0.0, values), RejectionKind.LENGTH)
    assert f"expected {len(layout)} values, got {len(layout) + delta}" in found.message


@pytest.mark.parametrize("layout", ALL_PORTS)
@settings(max_examples=10, deadline=None)
@given(data=st.data())
def test_non_finite_names_the_first_offending_field(
    layout: PortLayout, data: st.DataObject
) -> None:
    values = good_values(layout)
    i = data.draw(st.integers(0, len(layout) - 1), label="index")
    bad = data.draw(st.sampled_from([math.nan, math.inf, -math.inf]), label="value")
    values[i] = bad
    if i + 1 < len(layout):
        values[-1] = math.nan  # a later one is not the first
    found = rejected(layout, values, RejectionKind.NON_FINITE)
    text = {math.inf: "+Inf", -math.inf: "-Inf"}.get(bad, "NaN")
    assert found.field == layout.fields[i] and found.index == i
    assert f"field {layout.fields[i]} (index {i}) is {text}" in found.message


BOUNDED_PORTS = [
    pytest.param(layout, id=name)
    for name, layout in NAMED
    if np.isfinite(layout.lower).any() and layout.direction == "in"
]


@pytest.mark.parametrize("layout", BOUNDED_PORTS)
def test_a_value_beyond_its_plausible_range_is_refused_and_named(layout: PortLayout) -> None:
    for i in np.flatnonzero(np.isfinite(layout.lower) | np.isfinite(layout.upper)):
        values = good_values(layout)
        values[i] = layout.upper[i]
        assert validate(layout, values) is None  # the range itself is plausible
        for bad in (layout.upper[i] * (1 + 1e-9) + 1e-9, -1e300, 1e300):
            values[i] = bad
            found = rejected(layout, values, RejectionKind.OUT_OF_RANGE)
            assert found.field == layout.fields[i] and found.index == i
            assert f"field {layout.fields[i]} (index {i})" in found.message
            assert "plausible range" in found.message


def test_plausible_ranges_contain_the_joint_ranges_and_then_one_turn() -> None:
    robot = load_robot()
    lower, upper, _ = robot.slot_limits
    layout = KINDS["virtual"]
    for slot in robot.slots:
        lo, hi = lower[slot.index], upper[slot.index]
        if slot.unit == "deg" and math.isfinite(lo):
            assert layout.lower[slot.index] == pytest.approx(math.degrees(lo) - 360.0)
            assert layout.upper[slot.index] == pytest.approx(math.degrees(hi) + 360.0)
    x = layout.index("vehicle_x")
    assert layout.upper[x] == pytest.approx(1e3 * (upper[x] + 100.0))  # 100 m beyond the range
    theta = layout.index("vehicle_theta")
    assert layout.upper[theta] == pytest.approx(math.degrees(1e6))  # an unbounded angle
    hands = KINDS["hands"]
    assert hands.upper[hands.index("right_z")] == pytest.approx(1e4)  # 10 m: beyond any reach


def test_non_finite_time_stamp_is_rejected() -> None:
    layout = KINDS["virtual"]
    found = rejected(
        layout, TimedDoubleSeq(math.nan, good_values(layout)), RejectionKind.NON_FINITE
    )
    assert found.field == "tm" and "time stamp tm is NaN" in found.message


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize(
    "garbage",
    [None, "abc", 3.0, {"a": 1}, [[1.0, 2.0], [3.0]], [1.0, "x"], np.zeros((2, 2)), [1j]],
    ids=repr,
)
def test_non_numeric_or_nested_values_are_rejected_without_raising(kind: str, garbage: Any) -> None:
    layout = KINDS[kind]
    found = validate(layout, garbage)
    assert found is not None and f"port {layout.port}" in found.message
    assert found.kind in (RejectionKind.NOT_NUMERIC, RejectionKind.SHAPE)
    assert f"{len(layout)}" in found.message


@pytest.mark.parametrize("layout", POSE_PORTS)
@settings(max_examples=20, deadline=None)
@given(data=st.data())
def test_non_orthonormal_rotation_is_rejected_with_its_error(
    layout: PortLayout, data: st.DataObject
) -> None:
    values = good_values(layout)
    pose = data.draw(st.sampled_from(layout.poses), label="pose")
    element = data.draw(st.integers(0, 8), label="element")
    error = data.draw(st.floats(3e-6, 0.5) | st.floats(-0.5, -3e-6), label="error")
    values[pose.rotation + element] += error
    found = rejected(layout, values, RejectionKind.NOT_ORTHONORMAL)
    assert found.field == pose.label and found.index == pose.rotation
    first, last = layout.fields[pose.rotation], layout.fields[pose.rotation + 8]
    assert f"rotation {pose.label} ({first}…{last}" in found.message
    assert "max|RᵀR − I| = " in found.message
    reported = float(found.message.split("= ")[1].split(" ")[0])
    matrix = values[pose.rotation : pose.rotation + 9].reshape(3, 3)
    assert reported == pytest.approx(np.abs(matrix.T @ matrix - np.eye(3)).max(), rel=1e-2)


@pytest.mark.parametrize("layout", POSE_PORTS)
def test_rotation_within_tolerance_passes(layout: PortLayout) -> None:
    values = good_values(layout)
    values[layout.poses[-1].rotation] += 4e-7  # RᵀR − I ≈ 8e-7 ≤ 1e-6
    assert validate(layout, values) is None
    values[layout.poses[-1].rotation] += 2e-6
    assert validate(layout, values) is not None


@pytest.mark.parametrize("layout", POSE_PORTS)
@pytest.mark.parametrize("row", [0, 1, 2])
def test_reflection_is_rejected(layout: PortLayout, row: int) -> None:
    for pose in layout.poses:
        values = good_values(layout)
        start = pose.rotation + 3 * row
        values[start : start + 3] *= -1.0
        found = rejected(layout, values, RejectionKind.REFLECTION)
        assert found.field == pose.label
        assert f"rotation {pose.label}" in found.message and "determinant -1" in found.message


def test_the_first_bad_rotation_is_reported() -> None:
    layout = KINDS["hands"]
    values = good_values(layout)
    values[layout.pose("left").rotation] = -1.0  # left: reflection
    assert rejected(layout, values, RejectionKind.REFLECTION).field == "left_R"
    values[layout.pose("right").rotation] = 2.0  # right: not orthonormal, comes first
    assert rejected(layout, values, RejectionKind.NOT_ORTHONORMAL).field == "right_R"


# -------------------------------------------------------------------------------- HgMatrix
GOOD_HG = [[0.0, -1.0, 0.0, 10.0], [1.0, 0.0, 0.0, 20.0], [0.0, 0.0, 1.0, 56.0]]
WHERE = "setControlPointOffset.offset"


def hg_rejected(hg: Any, kind: RejectionKind) -> Rejection:
    found = validate_hg_matrix(hg, WHERE)
    assert found is not None, f"{hg!r} was accepted"
    assert found.kind is kind, found.message
    assert found.port == WHERE and found.message.startswith(WHERE)
    return found


def test_rigid_hg_matrix_passes() -> None:
    assert validate_hg_matrix(GOOD_HG) is None
    assert validate_hg_matrix(np.array(GOOD_HG)) is None


@pytest.mark.parametrize(
    "hg", [np.eye(4), np.zeros((3, 3)), np.zeros(12), GOOD_HG[:2], [1.0, 2.0]], ids=repr
)
def test_hg_matrix_of_the_wrong_shape(hg: Any) -> None:
    found = hg_rejected(hg, RejectionKind.SHAPE)
    assert "3×4" in found.message and f"{np.shape(hg)}" in found.message


@pytest.mark.parametrize("hg", [None, "eye", [[1.0, 0.0], [0.0]], [["a"] * 4] * 3], ids=repr)
def test_hg_matrix_that_is_not_numbers(hg: Any) -> None:
    found = validate_hg_matrix(hg, WHERE)
    assert found is not None and found.kind in (RejectionKind.NOT_NUMERIC, RejectionKind.SHAPE)
    assert found.message.startswith(WHERE)


@pytest.mark.parametrize(("row", "col"), [(0, 0), (1, 3), (2, 2)])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_hg_matrix_names_the_element(row: int, col: int, bad: float) -> None:
    hg = [list(r) for r in GOOD_HG]
    hg[row][col] = bad
    found = hg_rejected(hg, RejectionKind.NON_FINITE)
    assert found.field == f"[{row}][{col}]" and f"element [{row}][{col}] is" in found.message


def test_hg_matrix_whose_rotation_is_not_a_rotation() -> None:
    scaled = [[2.0 * v for v in r[:3]] + [r[3]] for r in GOOD_HG]
    found = hg_rejected(scaled, RejectionKind.NOT_ORTHONORMAL)
    assert "max|RᵀR − I| = 3" in found.message and "not rigid" in found.message
    mirrored = [list(r) for r in GOOD_HG]
    mirrored[2][2] = -1.0
    found = hg_rejected(mirrored, RejectionKind.REFLECTION)
    assert "determinant -1" in found.message


def test_an_offset_longer_than_any_reach_is_refused() -> None:
    hg = [list(r) for r in GOOD_HG]
    hg[0][3] = 1e300
    found = hg_rejected(hg, RejectionKind.OUT_OF_RANGE)
    assert "longer than 10000 mm" in found.message
    hg[0][3] = 9000.0
    assert validate_hg_matrix(hg) is None
