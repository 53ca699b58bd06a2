"""Data ports: port layouts, unit conversion at the boundary, validation.

* :class:`Stamped` — what a port value with a time stamp is (the framework's
  :class:`~redundancy.rtc.TimedDoubleSeq`: time stamp [s] + doubles).
* :class:`PortLayout` — names, order and units of a port's values; :mod:`.blocks` builds them
  from a robot description, :func:`module_ports` gives the redundancy module's own (spec §2;
  the sample system's other components are :mod:`redundancy.components.ports`).
* :func:`to_si` / :func:`from_si` and the pose helpers (:func:`xyzr_to_transforms`, …,
  :func:`hg_matrix_to_transform`) — port units (mm, degree, row-major rotations) ↔ SI (m, rad,
  4×4 transforms).
* :func:`validate` / :func:`validate_hg_matrix` — ``None`` or a :class:`Rejection` with a reason.
"""

from ..units import Unit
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
from .module import MODULE_NAME, module_ports
from .stamped import Stamped
from .validation import (
    ROTATION_TOLERANCE,
    Rejection,
    RejectionKind,
    validate,
    validate_hg_matrix,
)

__all__ = [
    "MODULE_NAME",
    "ROTATION_TOLERANCE",
    "Direction",
    "PortLayout",
    "PoseBlock",
    "Rejection",
    "RejectionKind",
    "Stamped",
    "Unit",
    "final_target_to_pose",
    "from_si",
    "hg_matrix_to_transform",
    "module_ports",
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
