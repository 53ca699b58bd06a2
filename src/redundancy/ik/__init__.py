"""Full inverse kinematics of the control points (:func:`solve_ik`) and random reachable targets
(:func:`random_targets`, the TRAC-IK benchmark protocol)."""

from .solve import IKResult, IKSolver, ik_solver, solve_ik
from .targets import random_configuration, random_targets

__all__ = [
    "IKResult",
    "IKSolver",
    "ik_solver",
    "random_configuration",
    "random_targets",
    "solve_ik",
]
