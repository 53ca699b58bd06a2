"""``package://PKG/PATH`` references, resolved through installed data packages.

A ROS-style ``package://PKG/PATH`` names ``PATH`` inside the data directory of package ``PKG``.
The directories searched, in order:

1. ``<entry>/cmeel.prefix/share/PKG`` for every entry of ``sys.path`` — where PyPI wheels built
   with cmeel install their data (``pip install example-robot-data`` puts its robots in
   ``site-packages/cmeel.prefix/share/example-robot-data``);
2. ``<prefix>/share/PKG`` for ``sys.prefix`` and every entry of ``AMENT_PREFIX_PATH`` (ROS 2
   installs, conda);
3. ``<entry>/PKG`` for every entry of ``ROS_PACKAGE_PATH`` (ROS 1 workspaces).

Nothing is downloaded or copied: a package that is not installed is reported, with the
directories searched.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = [
    "PACKAGE_SCHEME",
    "PackageNotFoundError",
    "package_dirs",
    "package_roots",
    "resolve_package_uri",
]

PACKAGE_SCHEME = "package://"


class PackageNotFoundError(LookupError):
    """A ``package://`` reference whose package is not installed (or whose file is missing)."""


def _share_dirs() -> list[Path]:
    dirs = [Path(entry or ".") / "cmeel.prefix" / "share" for entry in sys.path]
    prefixes = [sys.prefix, *os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)]
    dirs += [Path(prefix) / "share" for prefix in prefixes if prefix]
    dirs += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    unique: list[Path] = []
    for d in dirs:
        if d not in unique:
            unique.append(d)
    return unique


def package_roots(package: str) -> list[Path]:
    """Every installed data directory of ``package``, in search order (may be empty)."""
    return [d / package for d in _share_dirs() if (d / package).is_dir()]


def package_dirs() -> list[Path]:
    """The directories that contain data packages (Pinocchio's and MuJoCo's ``package_dirs``)."""
    return [d for d in _share_dirs() if d.is_dir()]


def resolve_package_uri(uri: str) -> Path:
    """The file a ``package://PKG/PATH`` reference names (:class:`PackageNotFoundError` if none)."""
    if not uri.startswith(PACKAGE_SCHEME):
        raise ValueError(f"{uri!r} is not a {PACKAGE_SCHEME} reference")
    package, _, relative = uri.removeprefix(PACKAGE_SCHEME).partition("/")
    if not package or not relative:
        raise PackageNotFoundError(f"{uri!r}: expected {PACKAGE_SCHEME}PKG/PATH")
    roots = package_roots(package)
    if not roots:
        searched = ", ".join(str(d) for d in _share_dirs())
        raise PackageNotFoundError(
            f"package {package!r} is not installed (searched {searched}); "
            f"install it, e.g. pip install {package}"
        )
    for root in roots:
        candidate = root / relative
        if candidate.is_file():
            return candidate.resolve()
    raise PackageNotFoundError(f"{relative!r} is not in package {package!r} (at {roots[0]})")
