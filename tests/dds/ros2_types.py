"""ROS 2-style IDL structs (what ``rosidl`` would generate from the ``.srv`` of docs/dds.md),
to check that the ``RedundancyConfig`` request is positionally the same CDR; and ROS 2's
``std_msgs/msg/Float64MultiArray``, defined here independently of ``redundancy.rtc.dds``, for
the foreign writers of ``test_foreign_writers.py``.

No ``from __future__ import annotations``: Cyclone DDS reads the field annotations.
"""

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int16, int64, uint32, uint64

if TYPE_CHECKING:
    Float64x12 = list[float]
else:
    from cyclonedds.idl.types import array

    Float64x12 = array[float64, 12]


@dataclass
class Mask(IdlStruct, typename="redundancy::msg::dds_::RedundantAxesMask_"):
    right_elbow: bool = False
    left_elbow: bool = False
    lumbar_rx: bool = False
    lumbar_ry: bool = False
    lumbar_rz: bool = False
    vehicle_x: bool = False
    vehicle_y: bool = False
    vehicle_theta: bool = False


@dataclass
class Limit(IdlStruct, typename="redundancy::msg::dds_::LimitValue_"):
    upper: float64 = 0.0
    lower: float64 = 0.0


@dataclass
class Limits(IdlStruct, typename="redundancy::msg::dds_::RedundantLimit_"):
    right_elbow: Limit = field(default_factory=Limit)
    left_elbow: Limit = field(default_factory=Limit)
    lumbar_rx: Limit = field(default_factory=Limit)
    lumbar_ry: Limit = field(default_factory=Limit)
    lumbar_rz: Limit = field(default_factory=Limit)
    vehicle_x: Limit = field(default_factory=Limit)
    vehicle_y: Limit = field(default_factory=Limit)
    vehicle_theta: Limit = field(default_factory=Limit)


@dataclass
class NamedAxis(IdlStruct, typename="redundancy::msg::dds_::NamedAxis_"):
    name: str = ""
    used: bool = False
    limit: Limit = field(default_factory=Limit)


if TYPE_CHECKING:
    NamedAxes = list[NamedAxis]
else:
    from cyclonedds.idl.types import sequence

    NamedAxes = sequence[NamedAxis]


@dataclass
class RosRequest(IdlStruct, typename="redundancy::srv::dds_::RedundancyConfig_Request_"):
    guid: uint64
    seq: int64
    operation: str
    mode: int16
    type: uint32
    is_hold_other_arm: bool
    redundancy: Mask
    offset: Float64x12
    limit: Limits
    named: bool = False
    axes: NamedAxes = field(default_factory=list)


# std_msgs, as rosidl generates them for rmw_cyclonedds (the foreign writers' data type)
if TYPE_CHECKING:
    RosDimensions = list["RosMultiArrayDimension"]
    RosDoubles = list[float]
else:
    from cyclonedds.idl.types import sequence

    RosDoubles = sequence[float64]


@dataclass
class RosMultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    label: str = ""
    size: uint32 = 0
    stride: uint32 = 0


if not TYPE_CHECKING:
    RosDimensions = sequence[RosMultiArrayDimension]


@dataclass
class RosMultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    dim: RosDimensions = field(default_factory=list)
    data_offset: uint32 = 0


@dataclass
class RosFloat64MultiArray(IdlStruct, typename="std_msgs::msg::dds_::Float64MultiArray_"):
    layout: RosMultiArrayLayout = field(default_factory=RosMultiArrayLayout)
    data: RosDoubles = field(default_factory=list)
