"""Model layer: robot files (URDF + virtual-model map), port layouts and units."""

from .collision import CollisionGeometry, CollisionShape
from .description import (
    ArmDescription,
    RealSlot,
    RedundantAxis,
    RobotDescription,
    SlotKind,
    VehicleDescription,
    VirtualSlot,
    WheelDescription,
)
from .loader import DEFAULT_ROBOT, load_robot, shipped_robots
from .packages import PackageNotFoundError, resolve_package_uri
from .robot_file import RobotFileError

__all__ = [
    "DEFAULT_ROBOT",
    "ArmDescription",
    "CollisionGeometry",
    "CollisionShape",
    "PackageNotFoundError",
    "RealSlot",
    "RedundantAxis",
    "RobotDescription",
    "RobotFileError",
    "SlotKind",
    "VehicleDescription",
    "VirtualSlot",
    "WheelDescription",
    "load_robot",
    "resolve_package_uri",
    "shipped_robots",
]

# Data ports: port layouts by (component, port), unit conversion, validation.
from .ports import (
    ROTATION_TOLERANCE,
    Direction,
    PortLayout,
    PoseBlock,
    Rejection,
    RejectionKind,
    Unit,
    final_target_to_pose,
    from_si,
    hg_matrix_to_transform,
    module_ports,
    pose_to_final_target,
    poses_from_port,
    poses_to_port,
    to_si,
    transform_to_hg_matrix,
    transforms_to_xyzr,
    validate,
    validate_hg_matrix,
    xyzr_to_transforms,
)

__all__ += [
    "ROTATION_TOLERANCE",
    "Direction",
    "PortLayout",
    "PoseBlock",
    "Rejection",
    "RejectionKind",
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
