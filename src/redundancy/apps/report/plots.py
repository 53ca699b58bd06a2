"""PNG plots of a run (matplotlib, Agg backend: no display needed).

* ``tracking_errors.png`` — position [mm] and angle [deg] errors over time, log scale: each
  control point under CP control against its target (``xyzR_out`` − ``xyzR_ref_out``), each
  held control point's drift, the redundant axes of T in modes 1 and 2; with the tolerances
  and the phases;
* ``redundant_axes.png`` — the redundant axes (``redun_cur_out``), their targets
  (``redun_ref_out``) and the ranges in force (``setRedundantAxesLimit``, mode 0);
* ``condition_number.png`` — ``status_out[1]`` (σmin/σmax) and the converged flag;
* ``joint_limits.png`` — every active coordinate of ``q_ref_out`` against the robot model's
  range;
* ``min_distance.png`` — the smallest self-collision distance of every cycle (the core's
  ``state_out``) with d_safe − 1 mm, the limit the summary checks;
* ``vehicle_path.png`` — the vehicle's path (x, y) in the odometry frame, from above.

Long runs are decimated to at most :data:`MAX_POINTS` points per line for drawing (every
k-th cycle; the figures of ``summary.json`` use every cycle).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from redundancy.apps.report.metrics import CycleErrors, PhaseResult, RunData, Tolerances
from redundancy.arrays import FloatArray
from redundancy.core import LimitValue
from redundancy.model import RobotDescription
from redundancy.model.ports import PortLayout

__all__ = ["MAX_POINTS", "LimitChange", "write_plots"]

MAX_POINTS = 20_000


@dataclass(frozen=True)
class LimitChange:
    """The redundant-axis ranges in force from ``time_s`` [s] on, by axis name (port units)."""

    time_s: float
    limits: Mapping[str, LimitValue]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _shade_phases(ax: Any, phases: Sequence[PhaseResult], label: bool = False) -> None:
    for k, phase in enumerate(phases):
        if k % 2:
            ax.axvspan(phase.start_s, phase.end_s, color="0.93", zorder=0, lw=0)
        if label:
            ax.text(
                0.5 * (phase.start_s + phase.end_s),
                1.0,
                str(k + 1),
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize=7,
                color="0.3",
            )


def write_plots(
    folder: Path,
    data: RunData,
    errors: CycleErrors,
    phases: Sequence[PhaseResult],
    robot: RobotDescription,
    layout: PortLayout,
    tolerances: Tolerances,
    limit_changes: Sequence[LimitChange],
    vehicle_path: FloatArray | None = None,
    *,
    dpi: int = 100,
) -> list[Path]:
    """Write the PNGs into ``folder`` (created); returns their paths.

    Args:
        data: the run's per-cycle arrays (port units).
        errors: their errors (:func:`~redundancy.apps.report.metrics.cycle_errors`).
        phases: the phase results (for shading and labels).
        robot: the robot description (ranges, names).
        layout: the hand-pose layout (``xyzR_out``).
        tolerances: the lines drawn on the error plot.
        limit_changes: the redundant-axis ranges over time (first entry: the start).
        vehicle_path: (N, 3) vehicle x [m], y [m], θ [rad] in the odometry frame, or None.
        dpi: resolution of the PNGs.
    """
    plt = _pyplot()
    folder.mkdir(parents=True, exist_ok=True)
    step = max(1, math.ceil(len(data.time) / MAX_POINTS))
    sl = slice(None, None, step)
    t = data.time[sl]
    written: list[Path] = []

    def save(fig: Any, name: str) -> None:
        path = folder / name
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        written.append(path)

    # ---- tracking errors and hold drift
    fig, (ax_p, ax_r) = plt.subplots(2, 1, figsize=(11, 6), sharex=True, layout="constrained")
    for ax, hand, drift, axes, floor in (
        (ax_p, errors.hand_mm, errors.drift_mm, errors.axes_mm, 1e-6),
        (ax_r, errors.hand_deg, errors.drift_deg, errors.axes_deg, 1e-7),
    ):
        for arm, name in enumerate(layout.pose_names):
            (line,) = ax.semilogy(t, np.maximum(hand[sl, arm], floor), lw=0.8, label=f"{name} hand")
            ax.semilogy(
                t,
                np.maximum(drift[sl, arm], floor),
                lw=0.8,
                ls="--",
                color=line.get_color(),
                label=f"{name} hand held: drift",
            )
        ax.semilogy(t, np.maximum(axes[sl], floor), lw=0.8, color="g", label="redundant axes of T")
    ax_p.axhline(tolerances.position_mm, color="k", ls=":", lw=0.8, label="tolerance")
    ax_p.axhline(tolerances.hold_moving_mm, color="r", ls=":", lw=0.8, label="hold, moving")
    ax_r.axhline(tolerances.angle_deg, color="k", ls=":", lw=0.8, label="tolerance")
    ax_p.set_ylabel("position error [mm]")
    ax_r.set_ylabel("angle error [deg]")
    ax_r.set_xlabel("time [s]")
    fig.suptitle(
        "controlled quantities − their targets (solid), held control points − their pose at "
        "the start of the hold (dashed)",
        fontsize=9,
    )
    for ax in (ax_p, ax_r):
        _shade_phases(ax, phases, label=ax is ax_p)
        ax.legend(loc="upper right", fontsize=7, ncol=2)
        ax.grid(True, which="major", alpha=0.3)
    save(fig, "tracking_errors.png")

    # ---- redundant axes against their ranges
    idx = {a.name: a.index for a in robot.redundant}
    units = {a.name: a.unit for a in robot.redundant}
    shown = [
        *robot.redundant_coordinates,
        *(a.name for a in robot.redundant if a.arm is not None),
    ]  # the axes that move (no dummies); SmartPal5: vehicle x, y, θ, waist ry, both elbows
    rows = math.ceil(len(shown) / 2)
    fig, axes = plt.subplots(
        rows, 2, figsize=(11, 8 * rows / 3), sharex=True, layout="constrained", squeeze=False
    )
    times = [c.time_s for c in limit_changes] + [float(data.time[-1])]
    for ax in axes.flat[len(shown) :]:
        ax.set_visible(False)
    for ax, axis in zip(axes.flat, shown, strict=False):
        ax.plot(t, data.redun_cur[sl, idx[axis]], lw=0.9, label="current")
        ax.plot(t, data.redun_ref[sl, idx[axis]], lw=0.8, ls="--", label="target")
        bounds: list[float] = []
        for k, change in enumerate(limit_changes):
            value = change.limits[axis]
            span = [times[k], times[k + 1]]
            for bound in (value.lower, value.upper):
                ax.plot(span, [bound, bound], color="r", lw=0.8)
                bounds.append(bound)
        ax.set_ylabel(f"{axis} [{units[axis]}]")
        _shade_phases(ax, phases)
        _fit_limits(ax, [data.redun_cur[:, idx[axis]], data.redun_ref[:, idx[axis]]], bounds)
        ax.grid(True, alpha=0.3)
    axes.flat[0].legend(loc="upper right", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("redundant axes (red: range in force, mode 0)", fontsize=10)
    save(fig, "redundant_axes.png")

    # ---- condition number
    fig, ax = plt.subplots(figsize=(11, 3.5), layout="constrained")
    ax.plot(t, data.status[sl, 1], lw=0.8, label="σmin/σmax (status_out[1])")
    ax.fill_between(
        t, 0, 1, where=data.status[sl, 0] < 0.5, color="orange", alpha=0.25, label="not converged"
    )
    ax.set_ylim(0, max(0.05, float(np.nanmax(data.status[:, 1])) * 1.1))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("condition σmin/σmax")
    _shade_phases(ax, phases, label=True)
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True, alpha=0.3)
    save(fig, "condition_number.png")

    # ---- smallest self-collision distance
    if data.min_distance.size and np.isfinite(data.min_distance).any():
        fig, ax = plt.subplots(figsize=(11, 3.5), layout="constrained")
        ax.plot(t, data.min_distance[sl], lw=0.8, label="smallest distance")
        ax.axhline(tolerances.min_distance_mm, color="r", ls=":", lw=0.8, label="d_safe − 1 mm")
        _shade_phases(ax, phases)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("self-collision distance [mm]")
        ax.set_ylim(bottom=0.0)
        ax.legend(loc="upper right", fontsize=8)
        save(fig, "min_distance.png")

    # ---- joints against limits
    lower, upper, _ = robot.active_limits
    active = list(robot.active)
    cols = 6
    rows = math.ceil(len(active) / cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(16, 2.3 * rows), sharex=True, layout="constrained"
    )
    for k, ax in enumerate(axes.flat):
        if k >= len(active):
            ax.axis("off")
            continue
        slot = robot.slots[active[k]]
        factor = 1.0 / slot.to_si
        ax.plot(t, data.q_ref[sl, slot.index], lw=0.8)
        bounds = [float(b) * factor for b in (lower[k], upper[k]) if np.isfinite(b)]
        for bound in bounds:
            ax.axhline(bound, color="r", lw=0.8)
        ax.set_title(f"{slot.name} [{slot.unit}]", fontsize=8)
        ax.tick_params(labelsize=7)
        _fit_limits(ax, [data.q_ref[:, slot.index]], bounds, every=not slot.kind.is_vehicle)
        ax.grid(True, alpha=0.3)
    fig.suptitle("q_ref_out of every active coordinate (red: robot model's range)", fontsize=10)
    save(fig, "joint_limits.png")

    # ---- vehicle path
    if vehicle_path is not None and len(vehicle_path) and robot.vehicle is not None:
        fig, ax = plt.subplots(figsize=(6, 6), layout="constrained")
        ax.plot(vehicle_path[sl, 0] * 1e3, vehicle_path[sl, 1] * 1e3, lw=1.0)
        ax.plot(vehicle_path[0, 0] * 1e3, vehicle_path[0, 1] * 1e3, "go", label="start")
        ax.plot(vehicle_path[-1, 0] * 1e3, vehicle_path[-1, 1] * 1e3, "rs", label="end")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [mm] (odometry frame)")
        ax.set_ylabel("y [mm]")
        ax.set_title("vehicle path (simulator)", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        save(fig, "vehicle_path.png")
    return written


def _fit_limits(
    ax: Any, data: Sequence[FloatArray], bounds: Sequence[float] = (), *, every: bool = False
) -> None:
    """Y range: the data with a margin, plus the ``bounds`` (limits) that lie near it (within
    the data's span, at least 10 units), or all of them (``every``); far-away limits are left
    out of view."""
    values = np.concatenate([s[np.isfinite(s)] for s in data])
    if values.size == 0:
        return
    lo, hi = float(values.min()), float(values.max())
    reach = max(hi - lo, 10.0)
    near = [b for b in bounds if np.isfinite(b) and (every or lo - reach <= b <= hi + reach)]
    lo, hi = min([lo, *near]), max([hi, *near])
    pad = max(0.08 * (hi - lo), 0.5)
    ax.set_ylim(lo - pad, hi + pad)
