"""The command-line argument types every ``redundancy`` command shares: ``type=`` functions for
:mod:`argparse` that turn a string into a checked value or raise
:class:`argparse.ArgumentTypeError` with the reason (argparse then prints a usage error, exit
status 2)."""

from __future__ import annotations

import argparse
import math

__all__ = ["dds_domain", "fraction", "positive_float", "tcp_port"]


def positive_float(text: str) -> float:
    """A finite number > 0 (a period, a duration [s])."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def fraction(text: str) -> float:
    """A number in [0, 1)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1), got {text!r}")
    return value


def dds_domain(text: str) -> int:
    """A DDS domain id, 0..232 (ROS 2's ``ROS_DOMAIN_ID``)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f"a DDS domain id is 0..232, got {value}")
    return value


def tcp_port(text: str) -> int:
    """A TCP port number, 0..65535 (0: any free port)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a port is 0..65535, got {value}")
    return value
