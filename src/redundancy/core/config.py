"""Tunable parameters of the redundancy solution core (all SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..solver import Damping

__all__ = ["CoreConfig"]


@dataclass(frozen=True)
class CoreConfig:
    """Parameters of :class:`RedundancySolutionCore`.

    * ``weights``: minimum-norm weight per active coordinate, by virtual-slot name (default 1 for
      every coordinate: the plain minimum norm in SI units, m for the vehicle translation, rad for
      every angle). A larger weight makes a coordinate move less.
    * ``damping``: the damped-least-squares law (see :mod:`redundancy.solver.damping`).
    * ``position_tolerance`` [m], ``angle_tolerance`` [rad]: convergence of control points
      (0.1 mm, 0.01°); ``redundant_angle_tolerance`` [rad], ``redundant_position_tolerance`` [m]:
      convergence of redundant axes (0.01°, 0.1 mm).
    * ``max_linear_speed`` [m/s], ``max_angular_speed`` [rad/s]: the largest control-point error
      corrected in one period (the error is clamped to speed × period); far targets are
      approached over several cycles.
    * ``velocity_scale``: factor on every velocity limit of the robot description (≤ 1 to run
      slower than the robot's limits).
    * ``max_iterations``: solves per cycle for limit handling (one Newton step per cycle; the
      closed loop converges over successive cycles).
    * ``follow_window_s`` [s], ``follow_position_tolerance`` [m], ``follow_angle_tolerance``
      [rad]: reference continuity (``docs/algorithms.md`` §1.1). When every active coordinate of
      ``q_cur_in`` lies within the range the commands of the last ``follow_window_s`` span in
      that coordinate (at least one command back), widened by the tolerance of its kind, the
      robot follows the commands — late, with a delay that changes, with repeated or skipped
      samples — and the cycle is solved from the latest command; otherwise from ``q_cur_in``.
      ``follow_window_s = 0`` always solves from ``q_cur_in``. ``lead_match_tolerance`` (port
      units): ``q_cur_in`` within it of the latest command is that command.
    * ``limit_margin``, ``limit_gain``: joint-limit avoidance in the null space of the tasks
      (``docs/algorithms.md`` §7.6): a coordinate closer to a position limit than
      ``limit_margin`` × its range gets a preferred step away from it, up to ``limit_gain`` ×
      its velocity limit at the limit; ``limit_margin = 0`` (the default) switches it off (the
      plain minimum norm); 0.1 is a tested setting.
    * ``collision_avoidance``: self-collision avoidance, a hard inequality above every task
      (``docs/algorithms.md`` §14): for each pair of the robot's collision shapes closer than
      ``collision_influence_distance`` [m] (0.10), the distance rate obeys the velocity damper
      ḋ ≥ −ξ (d − d_safe)/(d_influence − d_safe), ξ = ``collision_damper_speed`` [m/s] (0.5),
      d_safe = ``collision_safe_distance`` [m] (0.02), so the distance does not fall below
      d_safe. The distances are computed and reported (``out.min_distance_mm``,
      ``out.closest_pair``) also when it is off.
    * ``escape`` (on by default) and ``escape_*``: the way out of a stall
      (``docs/algorithms.md`` §7.7). When, in mode 0, the worst moving hand's error (in
      tolerances) has dropped by less than ``escape_progress`` of itself over
      ``escape_window_s`` [s] with the same targets, above its tolerance, and σmin/σmax ≤
      ``escape_condition`` — or when, at the rate of that window, it would not reach its
      tolerance within ``escape_horizon_s`` [s] (0: never; then only a goal reached sooner, at
      the velocity limits, is taken) — the core solves the inverse kinematics once (at most
      ``escape_restarts`` random restarts, no timeout: deterministic) from the command, within
      the cycle's bounds, with the held hand and the unselected elbows as further targets — with
      ``collision_avoidance`` on, clear of self-collision by ``collision_safe_distance`` + 10 mm
      (a retry from random starts: another configuration) — and replaces the moving hands' pose
      tasks by an attraction toward that configuration (a differential base turns, drives,
      turns), at ``escape_gain`` [1/s] × the distance (at most the velocity limits), until every
      moving hand is within ``escape_handover_m`` [m] and ``escape_handover_rad`` [rad] of its
      target and within half its error at the stall (then the pose tasks again); at most
      ``escape_attempts`` escapes per target.
    * ``swivel_fade``: (|a| fully off, |a| fully on, |b| off [m], |b| on [m]) of the smooth fade of
      elbow tasks near the undefined swivel cases.
    """

    weights: dict[str, float] = field(default_factory=dict)
    damping: Damping = field(default_factory=Damping)
    position_tolerance: float = 1e-4
    angle_tolerance: float = math.radians(0.01)
    redundant_angle_tolerance: float = math.radians(0.01)
    redundant_position_tolerance: float = 1e-4
    max_linear_speed: float = 0.5
    max_angular_speed: float = 1.0
    velocity_scale: float = 1.0
    max_iterations: int = 8
    follow_window_s: float = 0.1
    follow_position_tolerance: float = 1e-3
    follow_angle_tolerance: float = math.radians(0.2)
    lead_match_tolerance: float = 1e-6
    swivel_fade: tuple[float, float, float, float] = (0.02, 0.1, 0.004, 0.02)
    limit_margin: float = 0.0  # off by default (docs/algorithms.md §7.6)
    limit_gain: float = 0.3
    escape: bool = True
    escape_window_s: float = 0.3
    escape_progress: float = 0.02
    escape_condition: float = 1e-3
    escape_horizon_s: float = 10.0
    escape_gain: float = 5.0
    escape_handover_m: float = 0.01
    escape_handover_rad: float = math.radians(5.0)
    escape_restarts: int = 50
    escape_attempts: int = 5
    collision_avoidance: bool = True
    collision_safe_distance: float = 0.02
    collision_influence_distance: float = 0.10
    collision_damper_speed: float = 0.5

    def __post_init__(self) -> None:
        ds, di, xi = (
            self.collision_safe_distance,
            self.collision_influence_distance,
            self.collision_damper_speed,
        )
        if not all(math.isfinite(v) for v in (ds, di, xi)) or not (0.0 <= ds < di and xi > 0):
            raise ValueError(
                "collision margins need 0 ≤ collision_safe_distance < "
                f"collision_influence_distance and collision_damper_speed > 0, got {ds!r}, "
                f"{di!r}, {xi!r}"
            )
