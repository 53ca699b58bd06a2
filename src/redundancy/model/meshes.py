"""Mesh files of a URDF: where a ``<mesh filename=…>`` is, and its triangles.

A URDF names a mesh by ``package://PKG/PATH`` (resolved through the installed data packages,
:mod:`.packages`), by ``file://`` or by a path relative to the URDF's folder. :func:`load_mesh`
reads STL, OBJ, PLY, OFF and COLLADA (``.dae``, through pycollada) with trimesh and returns one
triangle mesh in the file's own frame and units, scaled by the URDF's ``scale``: vertices
(N, 3) float32 and faces (M, 3) int32. Results are cached per (file, scale).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .packages import PACKAGE_SCHEME, resolve_package_uri

__all__ = ["MeshError", "TriangleMesh", "load_mesh", "mesh_path"]


class MeshError(ValueError):
    """A mesh file that cannot be found or read (names the file)."""


@dataclass(frozen=True)
class TriangleMesh:
    """Triangles of one mesh file: ``vertices`` (N, 3) [m, the file's frame], ``faces`` (M, 3)
    vertex indices."""

    vertices: npt.NDArray[np.float32]
    faces: npt.NDArray[np.int32]


def mesh_path(filename: str, urdf_path: str | Path) -> Path:
    """The file a URDF ``<mesh filename=…>`` names (``package://``, ``file://`` or relative to the
    URDF's folder); :class:`MeshError` if there is none."""
    if filename.startswith(PACKAGE_SCHEME):
        try:
            return resolve_package_uri(filename)
        except (ValueError, LookupError) as error:
            raise MeshError(f"mesh {filename!r}: {error}") from None
    path = Path(filename.removeprefix("file://"))
    if not path.is_absolute():
        path = Path(urdf_path).parent / path
    if not path.is_file():
        raise MeshError(f"mesh {filename!r}: no file {path}")
    return path.resolve()


@functools.cache
def load_mesh(path: Path, scale: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> TriangleMesh:
    """The triangles of the mesh file at ``path``, scaled per axis (see the module docstring)."""
    import trimesh  # imported here: only drawing and simulating meshes need it

    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)
    except Exception as error:  # trimesh raises many types for a bad file
        raise MeshError(f"mesh {path}: cannot read it ({type(error).__name__}: {error})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"mesh {path}: no triangles")
    vertices = np.asarray(mesh.vertices, dtype=np.float64) * np.asarray(scale)
    return TriangleMesh(
        vertices=vertices.astype(np.float32), faces=np.asarray(mesh.faces, dtype=np.int32)
    )
