"""The service-port data types of ``RedundancyConfig`` (spec §2, ``RedundancyConfig.idl``).

Python names are snake_case; :func:`to_idl` / the ``from_idl`` class methods map them one to one
to the IDL's camelCase fields. Units are the port's: mm for vehicle x/y, degree for every angle.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from enum import IntEnum
from typing import Any, Self

__all__ = [
    "IDL_FIELDS",
    "LimitValue",
    "Mode",
    "RedundantAxesMask",
    "RedundantLimit",
    "ReturnCode",
    "ReturnID",
    "RightLeft",
]


class RightLeft(IntEnum):
    """Which arm(s) a call is about (IDL ``enum RightLeft``)."""

    RIGHT = 0
    LEFT = 1
    DUAL = 2


class Mode(IntEnum):
    """``selectMode``'s ``mode``: 0 CP, 1 redundant-axis-specified, 2 CP and redundant axes."""

    CP = 0
    REDUNDANT = 1
    CP_AND_REDUNDANT = 2


class ReturnCode(IntEnum):
    """``ReturnID.id`` values: 0 success, otherwise why the call was rejected."""

    OK = 0
    BAD_MODE = 1
    BAD_TYPE = 2
    BAD_ARGUMENT = 3
    NOT_FINITE = 4
    LOWER_ABOVE_UPPER = 5
    NOT_RIGID = 6
    NO_STATE = 7


@dataclass(frozen=True)
class ReturnID:
    """Result of a service call: ``id`` 0 is success; ``comment`` says what happened."""

    id: int
    comment: str = ""

    @property
    def ok(self) -> bool:
        return self.id == 0


# snake_case field → IDL field and redundant axis (robot description) name: the IDL structures
# are SmartPal5's (a robot whose redundant axes are these names); any robot takes the named forms
# of redundancy.core.service_forms
IDL_FIELDS: dict[str, tuple[str, str]] = {
    "right_elbow": ("rightElbow", "right_elbow"),
    "left_elbow": ("leftElbow", "left_elbow"),
    "lumbar_rx": ("lumbarRx", "waist_rx"),
    "lumbar_ry": ("lumbarRy", "waist_ry"),
    "lumbar_rz": ("lumbarRz", "waist_rz"),
    "vehicle_x": ("vehicleX", "vehicle_x"),
    "vehicle_y": ("vehicleY", "vehicle_y"),
    "vehicle_theta": ("vehicleTheta", "vehicle_theta"),
}


@dataclass(frozen=True)
class RedundantAxesMask:
    """Which redundant axes mode 0 may use (IDL ``RedundantAxesMask``); all by default."""

    right_elbow: bool = True
    left_elbow: bool = True
    lumbar_rx: bool = True
    lumbar_ry: bool = True
    lumbar_rz: bool = True
    vehicle_x: bool = True
    vehicle_y: bool = True
    vehicle_theta: bool = True

    def by_axis(self) -> dict[str, bool]:
        """Selection by redundant-axis name of the robot description (``waist_ry`` …)."""
        return {IDL_FIELDS[f.name][1]: bool(getattr(self, f.name)) for f in fields(self)}

    def to_idl(self) -> dict[str, bool]:
        return {IDL_FIELDS[k][0]: v for k, v in asdict(self).items()}

    @classmethod
    def from_axes(cls, selection: Mapping[str, bool]) -> Self:
        """The inverse of :meth:`by_axis` (every IDL axis name must be given)."""
        return cls(**{k: bool(selection[axis]) for k, (_, axis) in IDL_FIELDS.items()})

    @classmethod
    def from_idl(cls, data: dict[str, Any]) -> Self:
        return cls(**{k: data[idl] for k, (idl, _) in IDL_FIELDS.items()})


@dataclass(frozen=True)
class LimitValue:
    """A movable range in port units (IDL ``LimitValue``: ``upper`` first)."""

    upper: float
    lower: float

    def problem(self) -> str | None:
        """Why the range is unusable, or None."""
        if not (isinstance(self.upper, int | float) and isinstance(self.lower, int | float)):
            return "upper and lower must be numbers"
        if not (math.isfinite(self.upper) and math.isfinite(self.lower)):
            return f"non-finite bound (upper {self.upper}, lower {self.lower})"
        if self.lower > self.upper:
            return f"lower {self.lower} > upper {self.upper}"
        return None


@dataclass(frozen=True)
class RedundantLimit:
    """Movable ranges of the redundant axes (IDL ``RedundantLimit``), port units."""

    right_elbow: LimitValue
    left_elbow: LimitValue
    lumbar_rx: LimitValue
    lumbar_ry: LimitValue
    lumbar_rz: LimitValue
    vehicle_x: LimitValue
    vehicle_y: LimitValue
    vehicle_theta: LimitValue

    def by_axis(self) -> dict[str, LimitValue]:
        return {IDL_FIELDS[f.name][1]: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_axes(cls, limits: Mapping[str, LimitValue]) -> Self:
        """The inverse of :meth:`by_axis` (every IDL axis name must be given)."""
        return cls(**{k: limits[axis] for k, (_, axis) in IDL_FIELDS.items()})

    def to_idl(self) -> dict[str, dict[str, float]]:
        return {
            IDL_FIELDS[f.name][0]: {"upper": v.upper, "lower": v.lower}
            for f in fields(self)
            for v in (getattr(self, f.name),)
        }

    @classmethod
    def from_idl(cls, data: dict[str, Any]) -> Self:
        return cls(
            **{
                k: LimitValue(float(data[idl]["upper"]), float(data[idl]["lower"]))
                for k, (idl, _) in IDL_FIELDS.items()
            }
        )
