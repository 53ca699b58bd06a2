"""Validation of port values and ``HgMatrix`` arguments: a reason, never an exception.

Spec Part B: bad input on a port — wrong length, NaN/Inf, a rotation matrix that is not
orthonormal within 1e-6 or has determinant −1 — rejects that cycle's inputs, and a non-rigid
offset is a rejected service call. So does a finite value outside the field's plausible range
(:mod:`.plausible`: a joint a turn beyond its range, a vehicle or a target farther than any
reach, …), and an offset whose translation is longer than :data:`MAX_OFFSET_MM`.
:func:`validate` and :func:`validate_hg_matrix` return ``None`` when the value is fine, else
a :class:`Rejection` whose ``message`` names the port (or argument) and the offending field,
index or rotation. They never raise for bad data.

Rotation test: with ``R`` the 3×3 matrix (row-major on the port), the orthonormality error is
``max |RᵀR − I|`` (element-wise maximum); it must be ≤ ``tol`` (default 1e-6), and ``det R``
must be positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from redundancy.arrays import FloatArray

from .fast_check import looks_valid
from .layout import PortLayout
from .plausible import REACH
from .stamped import is_stamped

__all__ = [
    "MAX_OFFSET_MM",
    "ROTATION_TOLERANCE",
    "Rejection",
    "RejectionKind",
    "validate",
    "validate_hg_matrix",
]

ROTATION_TOLERANCE = 1e-6
MAX_OFFSET_MM = 1e3 * REACH  # a control point farther than any reach from its hand is absurd
_EYE = np.eye(3)


class RejectionKind(StrEnum):
    """Why a value was rejected."""

    NOT_NUMERIC = "not_numeric"  # not convertible to numbers at all
    SHAPE = "shape"  # not a flat sequence (port) / not 3×4 (HgMatrix)
    LENGTH = "length"  # flat, but the wrong number of values
    NON_FINITE = "non_finite"  # NaN or ±Inf
    NOT_ORTHONORMAL = "not_orthonormal"  # max |RᵀR − I| > tol
    REFLECTION = "reflection"  # orthonormal with determinant −1
    OUT_OF_RANGE = "out_of_range"  # finite, but outside the plausible range (.plausible)


@dataclass(frozen=True)
class Rejection:
    """A rejected value. ``port`` is the port name (or the service argument, e.g.
    ``setControlPointOffset.offset``); ``field``/``index`` locate the offending value ("tm" for
    the time stamp, a field name, a rotation such as ``right_R``, an HgMatrix element ``[1][3]``)
    when there is one. ``str(rejection)`` is the human-readable ``message``."""

    port: str
    kind: RejectionKind
    message: str
    field: str | None = None
    index: int | None = None

    def __str__(self) -> str:
        return self.message


def _describe_non_finite(value: float) -> str:
    if math.isnan(value):
        return "NaN"
    return "+Inf" if value > 0 else "-Inf"


def _as_array(values: object) -> FloatArray | str:
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        return str(exc)


def _rotation_checks(rotations: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Orthonormality errors ``max |RᵀR − I|`` and determinants of rotations given row-major,
    shape (k, 9)."""
    matrices = rotations.reshape(-1, 3, 3)
    with np.errstate(over="ignore", invalid="ignore"):  # 1e300 elements: inf, then refused
        gram = np.matmul(matrices.transpose(0, 2, 1), matrices)
        gram -= _EYE
        errors = np.abs(gram, out=gram).reshape(-1, 9).max(axis=1)
        return errors, np.linalg.det(matrices)


def _first_bad_rotation(rotations: FloatArray, tol: float) -> tuple[int, RejectionKind, str] | None:
    """The first of the rotations (row-major, shape (k, 9)) that is not a rotation: its
    position, the kind and the reason."""
    errors, dets = _rotation_checks(rotations)
    if errors.max() <= tol and dets.min() > 0.0:  # the fast path of every good cycle
        return None
    for k, (error, det) in enumerate(zip(errors.tolist(), dets.tolist(), strict=True)):
        found = _rotation_reason(error, det, tol)
        if found is not None:
            return k, *found
    return None


def _rotation_reason(error: float, det: float, tol: float) -> tuple[RejectionKind, str] | None:
    if not error <= tol:
        return (
            RejectionKind.NOT_ORTHONORMAL,
            f"is not orthonormal: max|RᵀR − I| = {error:.3g} > {tol:g}",
        )
    if det < 0.0:
        return RejectionKind.REFLECTION, f"has determinant {det:.6f}: a reflection, not a rotation"
    return None


def validate(
    layout: PortLayout, values: object, *, tol: float = ROTATION_TOLERANCE
) -> Rejection | None:
    """Check one value of the port ``layout``: ``None`` when it is fine, else the first problem.

    ``values`` is a port value with a time stamp (:class:`~.stamped.Stamped`, e.g.
    :class:`~redundancy.rtc.TimedDoubleSeq`: its stamp must be finite too) or any sequence
    or array. Checked in order: numbers, a flat sequence, the length, finiteness (the first
    non-finite field is named), every rotation of the layout's poses (orthonormal within
    ``tol``, determinant +1), then the plausible range of every field (``layout.lower`` …
    ``layout.upper``; the first field outside is named)."""
    port = layout.port
    data = values
    if is_stamped(values):
        if not math.isfinite(values.tm):
            text = f"port {port}: time stamp tm is {_describe_non_finite(values.tm)}"
            return Rejection(port, RejectionKind.NON_FINITE, text, field="tm")
        data = values.data
    array = _as_array(data)
    if isinstance(array, str):
        text = f"port {port}: expected {len(layout)} numbers, got {type(data).__name__} ({array})"
        return Rejection(port, RejectionKind.NOT_NUMERIC, text)
    if array.ndim != 1:
        text = f"port {port}: expected a flat sequence of {len(layout)} numbers, got shape "
        return Rejection(port, RejectionKind.SHAPE, f"{text}{array.shape}")
    if array.shape[0] != len(layout):
        text = f"port {port}: expected {len(layout)} values, got {array.shape[0]}"
        return Rejection(port, RejectionKind.LENGTH, text)
    rotation_index = layout.rotation_index
    lower, upper = layout.lower, layout.upper
    if looks_valid(array, rotation_index.reshape(-1, 9), tol, lower, upper):  # a good cycle
        return None
    finite = np.isfinite(array)
    if not finite.all():
        i = int(np.argmin(finite))
        name = layout.fields[i]
        text = f"port {port}: field {name} (index {i}) is {_describe_non_finite(array[i])}"
        return Rejection(port, RejectionKind.NON_FINITE, text, field=name, index=i)
    if layout.poses:
        bad = _first_bad_rotation(array[layout.rotation_index], tol)
        if bad is not None:
            k, kind, reason = bad
            pose = layout.poses[k]
            first, last = pose.rotation, pose.rotation + 8
            where = f"{layout.fields[first]}…{layout.fields[last]}, indices {first}–{last}"
            text = f"port {port}: rotation {pose.label} ({where}) {reason}"
            return Rejection(port, kind, text, field=pose.label, index=first)
    outside = (array < lower) | (array > upper)
    if outside.any():
        i = int(np.argmax(outside))
        name, unit = layout.fields[i], layout.units[i]
        text = (
            f"port {port}: field {name} (index {i}) = {array[i]:.6g} {unit} is outside its "
            f"plausible range [{lower[i]:.6g}, {upper[i]:.6g}] {unit}"
        )
        return Rejection(port, RejectionKind.OUT_OF_RANGE, text, field=name, index=i)
    return None


def validate_hg_matrix(
    hg: object, where: str = "HgMatrix", *, tol: float = ROTATION_TOLERANCE
) -> Rejection | None:
    """Check that ``hg`` is a rigid ``HgMatrix``: shape 3×4 of finite numbers whose left 3×3 is
    a rotation (orthonormal within ``tol``, determinant +1). ``where`` names it in the reason
    (e.g. ``"setControlPointOffset.offset"``). ``None`` when fine, else a :class:`Rejection`."""
    rows = _as_array(hg)
    if isinstance(rows, str):
        text = f"{where}: expected a 3×4 HgMatrix of numbers, got {type(hg).__name__} ({rows})"
        return Rejection(where, RejectionKind.NOT_NUMERIC, text)
    if rows.shape != (3, 4):
        text = f"{where}: expected a 3×4 HgMatrix (rotation | translation in mm), got shape "
        return Rejection(where, RejectionKind.SHAPE, f"{text}{rows.shape}")
    flat = rows.reshape(12)
    finite = np.isfinite(flat)
    if not finite.all():
        i = int(np.argmin(finite))
        name = f"[{i // 4}][{i % 4}]"
        text = f"{where}: element {name} is {_describe_non_finite(flat[i])}"
        return Rejection(where, RejectionKind.NON_FINITE, text, field=name, index=i)
    bad = _first_bad_rotation(rows[:, :3].reshape(1, 9), tol)
    if bad is not None:
        _, kind, reason = bad
        text = f"{where}: rotation part [0..2][0..2] {reason}; not rigid"
        return Rejection(where, kind, text, field="R")
    length = math.hypot(*(float(v) for v in rows[:, 3]))
    if length > MAX_OFFSET_MM:
        text = f"{where}: translation of {length:.6g} mm is longer than {MAX_OFFSET_MM:g} mm"
        return Rejection(where, RejectionKind.OUT_OF_RANGE, text, field="t")
    return None
