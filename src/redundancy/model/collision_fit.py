"""An authoring tool for robot files: capsules and boxes fitted to a URDF's collision meshes.

``python -m redundancy.model.collision_fit ROBOT [LINK ...] [box:LINK ...]`` prints the
``collision.shapes`` entries of a robot file for the links of ``ROBOT`` (a shipped name or a
robot file) whose ``<collision>`` geometry is a mesh (every such link, or the links named;
``box:LINK`` forces a box): for each mesh the capsule about its principal axis that contains
every vertex or, if it is 1.6 times smaller by volume, the box along its principal axes, in the
link frame (m); meshes under 3 cm in every direction are left out. The shipped files of TIAGo++,
PR2 and TIAGo Pro were written with it (and the good primitive shapes of their URDFs,
``collision.urdf``). It reads meshes through Pinocchio and coal, which the library itself never
does at run time.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

from .loader import load_robot

__all__ = ["fit_box", "fit_capsule", "mesh_shapes"]

MIN_SIZE = 0.03  # m: meshes smaller than this in every direction (finger segments) are left out
BOX_PREFERENCE = 1.6  # a capsule unless the box is this much smaller (capsule pairs are cheaper)


def fit_capsule(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(from, to, radius) of a capsule about the principal axis of ``points`` (k × 3) that
    contains them all."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    axis = vt[0]
    t = (points - centre) @ axis
    radial = points - centre - np.outer(t, axis)
    # centre the line between the extremes of the two other principal directions
    for k in (1, 2):
        proj = radial @ vt[k]
        centre = centre + 0.5 * (proj.max() + proj.min()) * vt[k]
    t = (points - centre) @ axis
    rho = np.linalg.norm(points - centre - np.outer(t, axis), axis=1)
    r = float(rho.max())
    reach = np.sqrt(np.maximum(r * r - rho * rho, 0.0))
    a, b = float(np.min(t + reach)), float(np.max(t - reach))
    if a > b:
        a = b = 0.5 * (a + b)
    return centre + a * axis, centre + b * axis, r


def fit_box(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(size, centre, rotation) of a box along the principal axes of ``points``."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    R = vt.T
    if np.linalg.det(R) < 0:
        R[:, 2] *= -1
    local = (points - centre) @ R
    lo, hi = local.min(axis=0), local.max(axis=0)
    return hi - lo, centre + R @ (0.5 * (lo + hi)), R


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    rpy = pin.rpy.matrixToRpy(R)
    return float(rpy[0]), float(rpy[1]), float(rpy[2])


def mesh_shapes(
    robot: str, links: list[str] | None = None, boxes: frozenset[str] = frozenset()
) -> dict[str, list[str]]:
    """The YAML lines of the fitted shapes, per link (see the module docstring); the links in
    ``boxes`` get boxes."""
    description = load_robot(robot)
    model = pin.buildModelFromUrdf(str(description.urdf_path))
    share = [str(p) for p in Path(description.urdf_path).parents]
    geometry = pin.buildGeomFromUrdf(
        model, str(description.urdf_path), pin.GeometryType.COLLISION, package_dirs=share
    )
    out: dict[str, list[str]] = {}
    for obj in geometry.geometryObjects:
        shape = obj.geometry
        if not hasattr(shape, "vertices"):
            continue
        frame = model.frames[obj.parentFrame]
        if links is not None and frame.name not in links:
            continue
        in_link = frame.placement.inverse() * obj.placement
        verts = np.asarray(shape.vertices())  # coal applies the URDF mesh scale
        points = (in_link.rotation @ verts.T).T + in_link.translation
        p, q, r = fit_capsule(points)
        size, centre, R = fit_box(points)
        capsule_volume = math.pi * r * r * (float(np.linalg.norm(q - p)) + 4.0 * r / 3.0)
        f = ", ".join
        if float(np.max(size)) < MIN_SIZE:
            continue
        box_volume = float(np.prod(size))
        if frame.name not in boxes and capsule_volume <= BOX_PREFERENCE * box_volume:
            line = (
                f"- capsule: {{from: [{f(f'{v:.4f}' for v in p)}], "
                f"to: [{f(f'{v:.4f}' for v in q)}], radius: {r:.4f}}}"
            )
        else:
            line = (
                f"- box: {{size: [{f(f'{v:.4f}' for v in size)}], "
                f"xyz: [{f(f'{v:.4f}' for v in centre)}], rpy: [{f(f'{v:.4f}' for v in _rpy(R))}]}}"
            )
        out.setdefault(frame.name, []).append(line)
    return out


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if not args:
        print(__doc__)
        return 2
    boxes = frozenset(a.removeprefix("box:") for a in args[1:] if a.startswith("box:"))
    named = [a for a in args[1:] if not a.startswith("box:")]
    for link, lines in mesh_shapes(args[0], named or None, boxes).items():
        print(f"    {link}:")
        for line in lines:
            print(f"      {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
