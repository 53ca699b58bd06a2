"""Whether a hand target dragged in the viewer can be reached: one bounded
:func:`redundancy.solve_ik` call for the dragged hand from the robot's current configuration, with
the core's redundant-axis selection, in the frame O (``docs/viewer.md``).

The call is bounded by its restarts (:data:`MAX_RESTARTS`), not by a clock, so the answer is the
same on a busy machine; an unreachable target costs a few milliseconds of the operator thread,
never the control loop's."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from redundancy.arrays import FloatArray
from redundancy.core.types import RightLeft
from redundancy.ik import solve_ik
from redundancy.kinematics.frames import OriginalFrame
from redundancy.model import RobotDescription
from redundancy.model.ports import PortLayout, poses_to_port

__all__ = ["MAX_RESTARTS", "Reach", "check_reach"]


MAX_RESTARTS = 4
"""Random restarts of a check."""
POSITION_TOLERANCE_MM = 0.1
ANGLE_TOLERANCE_DEG = 0.01


@dataclass(frozen=True)
class Reach:
    """The answer for one hand: reachable, or how far the best configuration found stays
    [mm, degree]."""

    arm: int
    reachable: bool
    position_error_mm: float
    angle_error_deg: float

    def text(self, name: str) -> str:
        if self.reachable:
            return f"{name}: reachable"
        return (
            f"{name}: out of reach by {self.position_error_mm:.1f} mm, {self.angle_error_deg:.2f}°"
        )


def check_reach(
    robot: RobotDescription,
    layout: PortLayout,
    arm: int,
    pose_in_O: FloatArray,
    q_cur: FloatArray,
    frame_O: tuple[float, float, float],
    selection: dict[str, bool] | None,
) -> Reach:
    """Can hand ``arm`` (0 right, 1 left) reach ``pose_in_O`` (4 × 4, m, in O) from ``q_cur``
    (``q_cur_in`` units) with the axes of ``selection`` (None: all)? ``frame_O``: O in the
    odometry frame (x, y [m], θ [rad])."""
    poses = np.tile(np.eye(4), (len(layout.pose_names), 1, 1))
    poses[arm] = pose_in_O
    xyzr = poses_to_port(layout, poses)
    result = solve_ik(
        robot,
        xyzr,
        type=RightLeft(arm),
        q_start=q_cur,
        mask=selection,
        frame=OriginalFrame(*frame_O),
        timeout_s=math.inf,  # bounded by the restarts: deterministic
        max_restarts=MAX_RESTARTS,
        position_tolerance=POSITION_TOLERANCE_MM * 1e-3,
        rotation_tolerance=np.radians(ANGLE_TOLERANCE_DEG),
    )
    return Reach(
        arm, bool(result.success), float(result.position_error_mm), float(result.angle_error_deg)
    )
