"""The command-line argument types every ``redundancy`` command shares: ``type=`` functions for
:mod:`argparse` that turn a string into a checked value or raise
:class:`argparse.ArgumentTypeError` with the reason (argparse then prints a usage error, exit
status 2)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

__all__ = [
    "add_robot_option",
    "add_system_option",
    "dds_domain",
    "fraction",
    "positive_float",
    "tcp_port",
]

N = TypeVar("N", int, float)


def _checked(text: str, kind: Callable[[str], N], ok: Callable[[N], bool], why: str) -> N:
    """``kind(text)`` if it parses and ``ok`` holds, else a usage error saying ``why``."""
    try:
        value = kind(text)
    except ValueError:
        noun = "a number" if kind is float else "an integer"
        raise argparse.ArgumentTypeError(f"not {noun}: {text!r}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"{why}, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (a period, a duration [s])."""
    return _checked(text, float, lambda v: math.isfinite(v) and v > 0, "must be a positive number")


def fraction(text: str) -> float:
    """A number in [0, 1)."""
    return _checked(text, float, lambda v: 0.0 <= v < 1.0, "must be in [0, 1)")


def dds_domain(text: str) -> int:
    """A DDS domain id, 0..232 (ROS 2's ``ROS_DOMAIN_ID``)."""
    return _checked(text, int, lambda v: 0 <= v <= 232, "a DDS domain id is 0..232")


def tcp_port(text: str) -> int:
    """A TCP port number, 0..65535 (0: any free port)."""
    return _checked(text, int, lambda v: 0 <= v <= 65535, "a port is 0..65535")


def add_robot_option(parser: argparse.ArgumentParser, default: str | None, tail: str) -> None:
    """``--robot NAME|FILE``: a shipped robot or a robot file; ``tail`` ends the help text
    (what the default is, what the robot changes)."""
    parser.add_argument(
        "--robot",
        default=default,
        metavar="NAME|FILE",
        help=f"a shipped robot (smartpal5, tiago_dual, pr2, tiago_pro) or a robot file ({tail})",
    )


def add_system_option(parser: argparse.ArgumentParser, default: Path) -> None:
    """``--system FILE``: the system file (default: the bundled ``sample_system.yaml``)."""
    parser.add_argument(
        "--system",
        type=Path,
        default=default,
        metavar="FILE",
        help="system file (default: the bundled sample_system.yaml)",
    )


def add_period_option(parser: argparse.ArgumentParser, default: float | None, help: str) -> None:
    """``--period S``: a positive period in seconds; ``help`` says what it sets and its default."""
    parser.add_argument("--period", type=positive_float, default=default, metavar="S", help=help)


def add_namespace_option(parser: argparse.ArgumentParser, help: str) -> None:
    """``--namespace NS``: a DDS topic namespace (default ``None``); ``help`` says its use."""
    parser.add_argument("--namespace", default=None, metavar="NS", help=help)
