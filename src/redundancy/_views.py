"""Arrays without an owner in compiled code: views of a packed workspace and arguments that the
caller holds, without a reference count (used by ``core.compiled`` and ``kinematics.distance``).

A view made by slicing and reshaping in numba shares its parent's reference count: every view
costs an increment and a decrement, and a reshape calls a C helper. The compiled cycle makes
about 115 views of its workspace per call and passes them on to the kernels it calls (each call
counts each array again), ≈ 4 µs a cycle (docs/benchmarks.md, issue 13). :func:`borrowed` makes
a C-contiguous view with no memory owner instead, so its reference counting does nothing;
:func:`unowned` the same for a whole array (an argument from Python: numba gives it an owner
when it unboxes it, and every call passing it on counts it).

Only for views that live inside one kernel call while the caller holds the packed array (the
workspace keeps it alive): never return a borrowed view to Python or keep it past the call.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np import arrayobj

from . import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)

__all__ = ["borrowed", "unowned"]

_make_array: Any = arrayobj.make_array  # numba's own helpers (untyped)
_populate_array: Any = arrayobj.populate_array
_unpack_tuple: Any = cgutils.unpack_tuple


@intrinsic
def _borrowed(typingctx: Any, pack: Any, offset: Any, shape: Any) -> Any:
    """``pack[offset : offset + prod(shape)].reshape(shape)`` (``pack`` a 1-D contiguous array,
    ``shape`` a tuple of integers) as a C-contiguous view without a memory owner. No bounds
    check: the workspace's layout table is right by construction (tests/core/test_workspace)."""
    if not isinstance(pack, types.Array) or pack.ndim != 1 or pack.layout != "C":
        return None
    if not isinstance(shape, types.UniTuple) or not isinstance(shape.dtype, types.Integer):
        return None
    if not isinstance(offset, types.Integer):
        return None
    ndim = shape.count
    view = types.Array(pack.dtype, ndim, "C")

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        src = _make_array(signature.args[0])(context, builder, value=args[0])
        start = context.cast(builder, args[1], signature.args[1], types.intp)
        dims = [
            context.cast(builder, d, signature.args[2].dtype, types.intp)
            for d in _unpack_tuple(builder, args[2], ndim)
        ]
        itemsize = context.get_abi_sizeof(context.get_data_type(pack.dtype))
        strides: list[Any] = []
        stride = context.get_constant(types.intp, itemsize)
        for d in reversed(dims):
            strides.insert(0, stride)
            stride = builder.mul(stride, d)
        out = _make_array(view)(context, builder)
        _populate_array(
            out,
            data=builder.gep(src.data, [start]),
            shape=dims,
            strides=strides,
            itemsize=context.get_constant(types.intp, itemsize),
            meminfo=None,
        )
        return out._getvalue()

    return view(pack, offset, shape), codegen


@intrinsic
def _unowned(typingctx: Any, array: Any) -> Any:
    """``array`` itself (same data, shape and strides) without a memory owner."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        src = _make_array(signature.args[0])(context, builder, value=args[0])
        out = _make_array(signature.return_type)(context, builder)
        _populate_array(
            out,
            data=src.data,
            shape=src.shape,
            strides=src.strides,
            itemsize=src.itemsize,
            meminfo=None,
        )
        return out._getvalue()

    return array(array), codegen


# what compiled code calls (the intrinsics without numba's typing context, for mypy)
borrowed = cast(Callable[..., np.ndarray], _borrowed)
unowned = cast(Callable[..., Any], _unowned)
