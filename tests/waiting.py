"""Bounded waits for a condition: the suite's only way to wait for something to happen.

A test never asserts a wall-clock duration (the machines are shared and noisy); it waits for a
condition with a bound generous enough for a fully loaded machine and fails with what it
waited for."""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["wait_until"]


def wait_until(
    condition: Callable[[], bool], timeout: float = 60.0, what: str = "", poll_s: float = 0.05
) -> None:
    """Poll ``condition`` every ``poll_s`` [s] until it holds; ``AssertionError`` naming
    ``what`` after ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"not within {timeout:g} s: {what or condition}")
        time.sleep(poll_s)
