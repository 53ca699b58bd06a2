"""redundancy: real-time redundancy resolution for dual-arm mobile manipulators.

>>> import redundancy as rd
>>> core = rd.RedundancySolutionCore(period=0.01)
"""

from .core import (
    CoreConfig,
    CycleOutput,
    LimitValue,
    Mode,
    RedundancySolutionCore,
    RedundantAxesMask,
    RedundantLimit,
    ReturnCode,
    ReturnID,
    RightLeft,
)
from .ik import IKResult, solve_ik
from .model import RobotDescription, RobotFileError, load_robot, shipped_robots

__version__ = "0.1.0"

__all__ = [
    "CoreConfig",
    "CycleOutput",
    "IKResult",
    "LimitValue",
    "Mode",
    "RedundancySolutionCore",
    "RedundantAxesMask",
    "RedundantLimit",
    "ReturnCode",
    "ReturnID",
    "RightLeft",
    "RobotDescription",
    "RobotFileError",
    "load_robot",
    "shipped_robots",
    "solve_ik",
]
