"""Conversions between port units and SI at the port boundary, and the pose helpers.

All functions are vectorised over a port's values with the scale vectors and index arrays each
:class:`~redundancy.model.ports.PortLayout` precomputed; they run every control cycle. They do
not validate (call :func:`~redundancy.model.ports.validate` first): a wrong length raises
``ValueError``, NaN passes through.

Conventions: SI inside (m, rad, s); poses are 4×4 homogeneous transforms ``T`` with the rotation
in ``T[:3, :3]`` and the translation in metres in ``T[:3, 3]``; on a port the translation is in
the position fields' unit (mm) and the rotation is row-major (``R00, R01, R02, R10, …``). The
frame of a pose is the port's (the original frame O for ``xyzR_*`` and final targets).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray

from .layout import PortLayout
from .stamped import Stamped, is_stamped

__all__ = [
    "final_target_to_pose",
    "from_si",
    "hg_matrix_to_transform",
    "pose_to_final_target",
    "poses_from_port",
    "poses_to_port",
    "to_si",
    "transform_to_hg_matrix",
    "transforms_to_xyzr",
    "xyzr_to_transforms",
]

PortValues = Stamped | npt.ArrayLike


def _values(layout: PortLayout, values: PortValues) -> FloatArray:
    data = values.data if is_stamped(values) else values
    array = np.asarray(data, dtype=np.float64)
    if array.shape != (len(layout),):
        raise ValueError(f"port {layout.port}: expected {len(layout)} values, got {array.shape}")
    return array


def to_si(layout: PortLayout, values: PortValues, out: FloatArray | None = None) -> FloatArray:
    """Port values (port units, e.g. mm, deg) → SI array (m, rad, …), shape ``(len(layout),)``.

    ``out`` (optional, float64, right shape) receives the result without allocating."""
    return np.multiply(_values(layout, values), layout.scale_to_si, out=out)


def from_si(layout: PortLayout, values: npt.ArrayLike, out: FloatArray | None = None) -> FloatArray:
    """SI values → port units, shape ``(len(layout),)``; wrap with ``TimedDoubleSeq(tm, ...)``
    to write the port. ``out`` receives the result without allocating."""
    return np.multiply(_values(layout, values), layout.scale_from_si, out=out)


# ------------------------------------------------------------------------------- poses
def poses_from_port(layout: PortLayout, values: PortValues) -> FloatArray:
    """The poses of a port as 4×4 SI transforms, shape ``(len(layout.poses), 4, 4)``, in the
    order of ``layout.poses``."""
    si = to_si(layout, values)
    k = len(layout.poses)
    transforms = np.zeros((k, 4, 4))
    transforms[:, :3, :3] = si[layout.rotation_index].reshape(k, 3, 3)
    transforms[:, :3, 3] = si[layout.position_index]
    transforms[:, 3, 3] = 1.0
    return transforms


def poses_to_port(
    layout: PortLayout, transforms: npt.ArrayLike, si_values: npt.ArrayLike | None = None
) -> FloatArray:
    """Port values (port units) with the poses set from 4×4 SI transforms (shape
    ``(len(layout.poses), 4, 4)``, in ``layout.poses`` order). The other fields come from
    ``si_values`` (SI, full length) or are 0."""
    k = len(layout.poses)
    poses = np.asarray(transforms, dtype=np.float64)
    if poses.shape != (k, 4, 4):
        raise ValueError(f"port {layout.port}: expected {k} transforms 4×4, got {poses.shape}")
    si = np.zeros(len(layout)) if si_values is None else _values(layout, si_values).copy()
    si[layout.rotation_index] = poses[:, :3, :3].reshape(k, 9)
    si[layout.position_index] = poses[:, :3, 3]
    return np.multiply(si, layout.scale_from_si, out=si)


def xyzr_to_transforms(layout: PortLayout, values: PortValues) -> tuple[FloatArray, FloatArray]:
    """A hand-pose port (``xyzR_in``, 24 values) → ``(T_right, T_left)``, 4×4 in metres, in the
    frame of the port (O). The pair follows ``layout.poses`` (the description's arm order)."""
    if len(layout.poses) != 2:
        raise ValueError(f"port {layout.port} carries {len(layout.poses)} poses, not two hands")
    transforms = poses_from_port(layout, values)
    return transforms[0], transforms[1]


def transforms_to_xyzr(layout: PortLayout, right: npt.ArrayLike, left: npt.ArrayLike) -> FloatArray:
    """``(T_right, T_left)`` (4×4, metres) → the 24 values of a hand-pose port (mm, row-major)."""
    return poses_to_port(layout, np.stack([np.asarray(right), np.asarray(left)]))


def final_target_to_pose(layout: PortLayout, values: PortValues) -> tuple[FloatArray, float]:
    """A final-target port (``xyzR_R_final_in``, 13 values) → ``(T, time)``: the 4×4 target in
    metres in O, and the interpolation time in seconds."""
    if len(layout.poses) != 1:
        raise ValueError(f"port {layout.port} carries {len(layout.poses)} poses, not one")
    si = to_si(layout, values)
    k_time = layout.index("time")
    transform = np.eye(4)
    transform[:3, :3] = si[layout.rotation_index[0]].reshape(3, 3)
    transform[:3, 3] = si[layout.position_index[0]]
    return transform, float(si[k_time])


def pose_to_final_target(layout: PortLayout, pose: npt.ArrayLike, time: float) -> FloatArray:
    """``(T, time)`` (4×4 in metres, seconds) → the 13 values of a final-target port."""
    si = np.zeros(len(layout))
    si[layout.index("time")] = time
    return poses_to_port(layout, np.asarray(pose, dtype=np.float64)[None], si)


# ---------------------------------------------------------------------------- HgMatrix
_MM_TO_M = np.array([1.0, 1.0, 1.0, 1e-3])
_M_TO_MM = np.array([1.0, 1.0, 1.0, 1e3])


def hg_matrix_to_transform(hg: npt.ArrayLike) -> FloatArray:
    """An IDL ``HgMatrix`` (``double[3][4]``: rotation | translation in mm, right-handed) → the
    4×4 homogeneous transform in metres. Validate with
    :func:`~redundancy.model.ports.validate_hg_matrix` first; a wrong shape raises."""
    rows = np.asarray(hg, dtype=np.float64)
    if rows.shape != (3, 4):
        raise ValueError(f"HgMatrix: expected shape (3, 4), got {rows.shape}")
    transform = np.eye(4)
    transform[:3] = rows * _MM_TO_M
    return transform


def transform_to_hg_matrix(transform: npt.ArrayLike) -> list[list[float]]:
    """A 4×4 homogeneous transform in metres → an ``HgMatrix`` as nested lists (3 rows of 4:
    rotation | translation in mm), the Python mapping of ``double[3][4]``."""
    matrix = np.asarray(transform, dtype=np.float64)
    if matrix.shape != (4, 4):
        raise ValueError(f"transform: expected shape (4, 4), got {matrix.shape}")
    rows: list[list[float]] = (matrix[:3] * _M_TO_MM).tolist()
    return rows
