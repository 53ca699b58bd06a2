"""Random reachable targets (the TRAC-IK protocol): the control-point poses of random
configurations within the joint limits, with the vehicle at the origin — and, since the core
avoids self-collision, free of it: a configuration whose robot-file collision shapes come closer
than :data:`CLEARANCE` (the core's d_safe, 0.02 m, plus 0.01 m) is drawn again.

Used by the benchmarks (``benchmarks/reach.py``, ``redundancy reach``) and the tests.
"""

from __future__ import annotations

import math

import numpy as np

from ..kinematics import Kinematics
from ..kinematics.collision import CollisionKinematics
from ..model import RobotDescription
from ..model.ports import module_ports, poses_to_port

__all__ = ["random_configuration", "random_targets"]

UNBOUNDED = math.pi  # rad: an unbounded revolute joint is drawn within ±π
CLEARANCE = 0.03
"""Smallest distance [m] between the collision shapes of a drawn configuration."""
MAX_DRAWS = 1000
"""Draws per target before giving up (a robot that is never free of collision is an error)."""


def random_configuration(robot: RobotDescription, rng: np.random.Generator) -> np.ndarray:
    """A configuration in ``q_cur_in`` units (mm, degree): every torso and arm coordinate drawn
    uniformly within its limits (an unbounded one within ±π), the vehicle at the origin, the
    other slots (dummies, pass-through joints) at ``home``."""
    q = robot.home_virtual()
    lower, upper, _ = robot.active_limits
    lo = np.where(np.isfinite(lower), lower, -UNBOUNDED)
    hi = np.where(np.isfinite(upper), upper, UNBOUNDED)
    draw = rng.uniform(lo, hi)
    active = np.array(robot.active)
    q[active] = draw
    for name in robot.base_names:
        q[robot.index(name)] = 0.0
    port: np.ndarray = q / robot.to_si
    return port


def random_targets(robot: RobotDescription, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random reachable targets: (configurations (n × slots, port units), their
    control-point poses (n × 24, ``xyzR_in`` layout: mm, row-major rotations, frame O = the
    odometry frame with the vehicle at its origin))."""
    rng = np.random.default_rng(seed)
    kin = Kinematics(robot)
    collision = CollisionKinematics(robot, kin.pin, CLEARANCE) if robot.collision.pairs else None
    layout = module_ports(robot)["xyzR_out"]
    qs = np.zeros((n, robot.n_slots))
    poses = np.zeros((n, len(layout)))
    for k in range(n):
        for _ in range(MAX_DRAWS):
            q = random_configuration(robot, rng)
            kin.update(q * robot.to_si)
            if collision is None:
                break
            collision.update_pinocchio(kin.data)
            if collision.min_distance >= CLEARANCE:
                break
        else:
            raise RuntimeError(
                f"{robot.name}: no configuration free of self-collision in {MAX_DRAWS} draws"
            )
        qs[k] = q
        poses[k] = poses_to_port(layout, kin.control_point)
    return qs, poses
