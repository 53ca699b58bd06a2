"""The service's named forms, for any robot (``shared/spec/robot-file.md``, "The service for any
robot"): ``select_redundancy({axis: bool})`` and ``set_redundant_axes_limit({axis: (lower,
upper)})`` in port units, beside the IDL structures, which stay SmartPal5's.

The core keeps its service state by axis name (the robot's ``redundant_names``); these helpers
turn either form into that state, or into the reason it is refused (an unknown name, a value
that is no boolean or no range), which changes nothing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..model import RobotDescription
from .types import IDL_FIELDS, LimitValue, RedundantAxesMask, RedundantLimit

__all__ = ["IDL_AXES", "default_limits", "has_idl_axes", "limits_from", "selection_from"]

IDL_AXES = frozenset(axis for _, axis in IDL_FIELDS.values())
"""The redundant-axis names the IDL structures carry (SmartPal5's)."""


def has_idl_axes(robot: RobotDescription) -> bool:
    """True when the robot's redundant axes are the IDL structures' (SmartPal5)."""
    return set(robot.redundant_names) == IDL_AXES


def _unknown(robot: RobotDescription, names: list[str]) -> str | None:
    bad = [n for n in names if n not in robot.redundant_names]
    if not bad:
        return None
    return f"unknown redundant axes {bad}; {robot.name} has {list(robot.redundant_names)}"


def selection_from(robot: RobotDescription, value: Any) -> dict[str, bool] | str:
    """The selection by axis name of a :class:`RedundantAxesMask` (SmartPal5) or a mapping
    ``{axis: bool}`` (axes left out: not used), or why it is refused."""
    if isinstance(value, RedundantAxesMask):
        if not has_idl_axes(robot):
            return f"{robot.name} takes the named form {{axis: bool}}, not a RedundantAxesMask"
        bad = [k for k, v in vars(value).items() if not isinstance(v, bool | np.bool_)]
        if bad:
            return f"mask fields must be booleans: {bad}"
        return {name: bool(v) for name, v in value.by_axis().items()}
    if not isinstance(value, Mapping):
        return "expected a RedundantAxesMask or a mapping {axis name: bool}"
    names = [str(k) for k in value]
    problem = _unknown(robot, names)
    if problem is not None:
        return problem
    bad = [k for k, v in value.items() if not isinstance(v, bool | np.bool_)]
    if bad:
        return f"values must be booleans: {bad}"
    return {name: bool(value.get(name, False)) for name in robot.redundant_names}


def _limit_value(name: str, value: Any) -> LimitValue | str:
    if isinstance(value, LimitValue):
        limit = value
    elif isinstance(value, list | tuple) and len(value) == 2:
        lower, upper = value
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            return f"{name}: expected (lower, upper) numbers, got {value!r}"
        limit = LimitValue(upper=float(upper), lower=float(lower))
    else:
        return f"{name}: expected (lower, upper) in port units, got {value!r}"
    problem = limit.problem()
    return f"{name}: {problem}" if problem is not None else limit


def limits_from(
    robot: RobotDescription, current: Mapping[str, LimitValue], value: Any
) -> dict[str, LimitValue] | str:
    """The limits by axis name after a :class:`RedundantLimit` (SmartPal5; every axis) or a
    mapping ``{axis: (lower, upper)}`` (axes left out keep ``current``), or why they are
    refused (the message starts with the axis name)."""
    if isinstance(value, RedundantLimit):
        if not has_idl_axes(robot):
            return f"{robot.name} takes the named form {{axis: (lower, upper)}}"
        items: Mapping[str, Any] = value.by_axis()
    elif isinstance(value, Mapping):
        items = {str(k): v for k, v in value.items()}
        problem = _unknown(robot, list(items))
        if problem is not None:
            return problem
    else:
        return "expected a RedundantLimit or a mapping {axis name: (lower, upper)}"
    out = dict(current)
    for name, given in items.items():
        limit = _limit_value(name, given)
        if isinstance(limit, str):
            return limit
        out[name] = limit
    return out


def default_limits(
    robot: RobotDescription,
    axis_column: Mapping[str, int | None],
    model_lower: Any,
    model_upper: Any,
    unbounded: float,
) -> dict[str, LimitValue]:
    """The model's limits by axis name (port units): elbow angles and dummy axes ±180°; a
    coordinate the model leaves unbounded: ±``unbounded`` (SI)."""
    values: dict[str, LimitValue] = {}
    for axis in robot.redundant:
        col = axis_column.get(axis.name)
        lo, hi = -math.pi, math.pi
        if axis.arm is None and col is not None:
            lo, hi = float(model_lower[col]), float(model_upper[col])
        lo, hi = max(lo, -unbounded), min(hi, unbounded)
        values[axis.name] = LimitValue(upper=hi / axis.to_si, lower=lo / axis.to_si)
    return values
