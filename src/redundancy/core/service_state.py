"""A saved service state (``RedundancySolutionCore.service_state``) read back as the service
calls that restore it."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..kinematics import OriginalFrame
from .types import IDL_FIELDS, RedundantAxesMask, RedundantLimit, RightLeft

__all__ = ["saved_calls"]


def _saved_selection(saved: Mapping[str, Any]) -> RedundantAxesMask | dict[str, bool]:
    """A saved selection: by axis name, or (states saved before the named forms) IDL fields."""
    idl = {idl for idl, _ in IDL_FIELDS.values()}
    if set(saved) == idl:
        return RedundantAxesMask.from_idl(dict(saved))
    return {str(k): v for k, v in saved.items()}


def _saved_limits(saved: Mapping[str, Any]) -> RedundantLimit | dict[str, tuple[float, float]]:
    """Saved limits: ``{axis: [lower, upper]}``, or (older states) the IDL structure."""
    if all(isinstance(v, Mapping) for v in saved.values()):
        return RedundantLimit.from_idl(dict(saved))
    return {str(k): (float(v[0]), float(v[1])) for k, v in saved.items()}


def saved_calls(
    state: Mapping[str, Any], n_arms: int
) -> tuple[OriginalFrame, list[tuple[str, tuple[Any, ...]]]] | str:
    """The original frame O and the calls (operation, arguments) that restore ``state`` on a
    core with ``n_arms`` arms, or why ``state`` is not a saved service state. The calls are not
    checked here: the core makes them on a scratch core first."""
    try:
        frame = OriginalFrame(*(float(v) for v in state["original_frame"]))
        calls: list[tuple[str, tuple[Any, ...]]] = [
            (
                "select_mode",
                (int(state["mode"]), int(state["type"]), bool(state["hold_other_arm"])),
            ),
            ("select_redundancy", (_saved_selection(state["redundancy"]),)),
            ("set_redundant_axes_limit", (_saved_limits(state["limits"]),)),
        ]
        sides = (RightLeft.RIGHT, RightLeft.LEFT)[:n_arms]
        offsets = list(state["offsets"])
        calls += [("set_control_point_offset", (int(s), offsets[s])) for s in sides]
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as error:
        return f"not a saved service state: {error!r}"
    return frame, calls
