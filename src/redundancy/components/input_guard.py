"""Guards of the components' in-ports: a value from another process must fit its port layout.

:func:`guard_in_ports` gives every in-port of a component the guard of its
:class:`~redundancy.model.ports.PortLayout` (:mod:`redundancy.rtc.guard`): a sample that
:func:`~redundancy.model.ports.validate` rejects — wrong length, NaN/Inf, a rotation that is
not one, a value beyond its plausible range — is refused before it reaches the port, and a
sample of more numbers than the layout has is refused by its size, undecoded. The DDS
transport applies these guards to everything it delivers; the component keeps its last good
value, counts the refusal (``component.refused_samples``) and logs once per episode.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from redundancy.rtc import TimedDoubleSeq

from ..model.ports import PortLayout, validate
from ..rtc import Component

__all__ = ["guard_in_ports", "layout_check"]


def layout_check(layout: PortLayout) -> Callable[[Any], str | None]:
    """The guard's check of ``layout``: ``None`` for a valid value, else the reason."""

    def check(value: Any) -> str | None:
        rejection = validate(layout, value)
        return None if rejection is None else rejection.message

    return check


def guard_in_ports(component: Component, layouts: Mapping[str, PortLayout]) -> None:
    """Guard every in-port of ``component`` with the layout of the same name in ``layouts``.

    Each check runs once here, so that the compiled validation (numba, ≈ 0.5 s to load from its
    cache in a fresh process) is loaded now, not in the cycle that receives the first sample.

    Raises:
        KeyError: an in-port without a layout (every in-port must be guarded).
    """
    for name, port in component.in_ports.items():
        layout = layouts[name]
        check = layout_check(layout)
        check(TimedDoubleSeq(0.0, np.zeros(len(layout))))  # loads the compiled check now
        port.set_guard(check, len(layout), component.logger)
