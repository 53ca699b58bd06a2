"""Model layer: robot files (URDF + virtual-model map); the data ports (layouts, units,
conversion, validation) are :mod:`redundancy.model.ports`."""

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
