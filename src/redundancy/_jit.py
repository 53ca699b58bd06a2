"""Where numba caches the compiled kernels of this package.

numba invalidates a cached function only when the function's own source file changes, not when a
kernel it calls (in another file) does. So the cache of this package lives in a folder named after
a hash of every kernel source file: editing any of them starts a fresh cache. A user's own
``NUMBA_CACHE_DIR`` wins. Import this module before defining any ``@njit(cache=True)`` kernel.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

__all__ = ["CACHE_DIR"]

_ROOT = Path(__file__).parent
KERNEL_FILES = (
    "_views.py",
    "kinematics/kernels.py",
    "kinematics/distance.py",
    "core/compiled.py",
    "core/packed.py",
    "core/escape.py",
    "core/escape_path.py",
    "core/lead.py",
    "solver/compiled.py",
    "solver/damped_ls.py",
    "solver/level_zero.py",
    "solver/dense.py",
    "solver/eigen.py",
    "solver/differential.py",
    "solver/limit_avoidance.py",
    "ik/kernel.py",
    "model/ports/fast_check.py",
)


def _cache_dir() -> str:
    digest = hashlib.sha256()
    for name in KERNEL_FILES:
        path = _ROOT / name
        if path.exists():
            digest.update(path.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return str(base / "redundancy" / "numba" / digest.hexdigest()[:16])


CACHE_DIR = os.environ.get("NUMBA_CACHE_DIR") or _cache_dir()
if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = CACHE_DIR  # type: ignore[attr-defined]
