"""``TimedDoubleSeq``: the value carried by every data port (OpenRTM's ``RTC::TimedDoubleSeq``)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any, overload

import numpy as np
import numpy.typing as npt

__all__ = ["TimedDoubleSeq"]

_FLOAT64 = np.dtype(np.float64)


@dataclass(frozen=True, init=False, slots=True)
class TimedDoubleSeq:
    """A time stamp and a sequence of doubles; a frozen dataclass.

    ``tm`` is the time stamp in seconds (OpenRTM's ``sec + nsec·1e-9``, on the execution
    context's clock, simulated or real). ``data`` is a ``tuple[float, ...]`` in the port's units
    (the port's layout says which): a tuple rather than a numpy
    array so the value is hashable, compares exactly with ``==`` and is safe to share between
    components. Use :meth:`to_array` (or ``np.asarray(msg)``) to compute with it.

    The constructor accepts any sequence or 1-D array of numbers and stores Python floats; it
    does not validate the values (NaN and Inf are kept, so
    a validator can report them). Data that is not 1-D raises
    ``ValueError``.
    """

    tm: float
    data: tuple[float, ...]

    def __init__(self, tm: float, data: Iterable[float] | npt.ArrayLike = ()) -> None:
        if type(data) is np.ndarray and data.dtype == _FLOAT64 and data.ndim == 1:
            # the common case (a component's computed array): tolist() gives Python floats
            object.__setattr__(self, "tm", float(tm))
            object.__setattr__(self, "data", tuple(data.tolist()))
            return
        array = np.asarray(data if not isinstance(data, Iterator) else list(data), np.float64)
        if array.ndim != 1:
            raise ValueError(f"TimedDoubleSeq data must be 1-D, got shape {array.shape}")
        object.__setattr__(self, "tm", float(tm))
        object.__setattr__(self, "data", tuple(array.tolist()))

    @classmethod
    def of_floats(cls, tm: float, data: tuple[float, ...]) -> TimedDoubleSeq:
        """From a tuple that already holds Python floats (no conversion, no copy): the fast
        path of code that assembles a value from other values' ``data``."""
        value = object.__new__(cls)
        object.__setattr__(value, "tm", float(tm))
        object.__setattr__(value, "data", data)
        return value

    @classmethod
    def of(cls, tm: float, *values: float) -> TimedDoubleSeq:
        """``TimedDoubleSeq.of(0.0, 1.0, 2.0)``: the values given one by one."""
        return cls(tm, values)

    def to_array(self) -> npt.NDArray[np.float64]:
        """A new (writable) float64 array of ``data``."""
        return np.array(self.data, dtype=np.float64)

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> npt.NDArray[Any]:
        return np.array(self.data, dtype=np.float64 if dtype is None else dtype)

    def __len__(self) -> int:
        return len(self.data)

    def __iter__(self) -> Iterator[float]:
        return iter(self.data)

    @overload
    def __getitem__(self, index: int) -> float: ...
    @overload
    def __getitem__(self, index: slice) -> tuple[float, ...]: ...
    def __getitem__(self, index: int | slice) -> float | tuple[float, ...]:
        return self.data[index]
