"""Data ports: port layouts, unit conversion at the boundary, validation.

* :class:`Stamped` — what a port value with a time stamp is (the framework's
  :class:`~redundancy.rtc.TimedDoubleSeq`: time stamp [s] + doubles).
* :class:`PortLayout` — names, order and units of a port's values; :func:`port_catalog` gives
  the layouts of every port of the specification by ``(component, port)``, built from a robot
  description.
* :func:`to_si` / :func:`from_si` and the pose helpers (:func:`xyzr_to_transforms`, …,
  :func:`hg_matrix_to_transform`) — port units (mm, degree, row-major rotations) ↔ SI (m, rad,
  4×4 transforms).
* :func:`validate` / :func:`validate_hg_matrix` — ``None`` or a :class:`Rejection` with a reason.
"""

from ..units import Unit
from .catalog import Component, PortCatalog, build_port_catalog, port_catalog
from .conversions import (
    final_target_to_pose,
    from_si,
    hg_matrix_to_transform,
    pose_to_final_target,
    poses_from_port,
    poses_to_port,
    to_si,
    transform_to_hg_matrix,
    transforms_to_xyzr,
    xyzr_to_transforms,
)
from .layout import Direction, PortLayout, PoseBlock
from .stamped import Stamped
from .validation import (
    ROTATION_TOLERANCE,
    Rejection,
    RejectionKind,
    validate,
    validate_hg_matrix,
)

__all__ = [
    "ROTATION_TOLERANCE",
    "Component",
    "Direction",
    "PortCatalog",
    "PortLayout",
    "PoseBlock",
    "Rejection",
    "RejectionKind",
    "Stamped",
    "Unit",
    "build_port_catalog",
    "final_target_to_pose",
    "from_si",
    "hg_matrix_to_transform",
    "port_catalog",
    "pose_to_final_target",
    "poses_from_port",
    "poses_to_port",
    "to_si",
    "transform_to_hg_matrix",
    "transforms_to_xyzr",
    "validate",
    "validate_hg_matrix",
    "xyzr_to_transforms",
]
