"""The NumPy array types of the library's annotations, declared once.

``FloatArray`` holds values in SI units unless a docstring says otherwise (m, rad, s), or the
port units of the spec (mm, degree) at the port boundary; ``IndexArray`` holds indices into
another array; ``BoolArray`` holds masks.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["BoolArray", "FloatArray", "IndexArray"]

FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]
