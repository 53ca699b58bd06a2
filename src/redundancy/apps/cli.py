"""The ``redundancy`` command line: ``redundancy [--version] <command> [options]``.

This module only builds the parser and dispatches. Each command lives in its own module of
:mod:`redundancy.apps` (``demo`` today; ``run``, ``component``, ``view`` later) and is listed in
:data:`COMMANDS`. A command module provides (see :class:`Command`):

* ``NAME`` — the command word, ``HELP`` — one line for ``redundancy --help``,
  ``DESCRIPTION`` — the text of ``redundancy NAME --help``;
* ``configure(parser)`` — add the command's options to its sub-parser;
* ``run(args) -> int`` — do the work and return the exit status.

Every command module is imported to build the parser, so its top-level imports must stay light
(the standard library): import NumPy, Pinocchio and the library inside ``run``. That keeps
``redundancy --help`` and ``--version`` fast.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence
from importlib import metadata
from typing import Protocol, cast

__all__ = ["COMMANDS", "Command", "build_parser", "main", "package_version"]

COMMANDS: tuple[str, ...] = (
    "redundancy.apps.demo",
    "redundancy.apps.run",
    "redundancy.apps.component",
    "redundancy.apps.view",
    "redundancy.apps.reach",
)
"""The command modules, in the order ``--help`` lists them. Add new commands here."""


class Command(Protocol):
    """What a command module provides (module attributes and functions)."""

    NAME: str
    HELP: str
    DESCRIPTION: str

    def configure(self, parser: argparse.ArgumentParser) -> None: ...

    def run(self, args: argparse.Namespace) -> int: ...


def package_version() -> str:
    """The installed version of the ``redundancy`` distribution (the package's own
    ``__version__`` when it is not installed, e.g. run from a source tree)."""
    try:
        return metadata.version("redundancy")
    except metadata.PackageNotFoundError:
        from redundancy import __version__

        return __version__


def load_commands() -> dict[str, Command]:
    """The command modules by command word."""
    commands: dict[str, Command] = {}
    for module_name in COMMANDS:
        command = cast(Command, importlib.import_module(module_name))
        if command.NAME in commands:
            raise RuntimeError(f"two command modules define {command.NAME!r}")
        commands[command.NAME] = command
    return commands


def build_parser(commands: dict[str, Command] | None = None) -> argparse.ArgumentParser:
    """The ``redundancy`` parser with one sub-parser per command."""
    commands = load_commands() if commands is None else commands
    parser = argparse.ArgumentParser(
        prog="redundancy",
        description="Real-time redundancy resolution for dual-arm mobile manipulators "
        "(a Python RedundancySolutionCore for SmartPal5 and others).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    sub = parser.add_subparsers(dest="command", metavar="<command>", title="commands")
    for name, command in commands.items():
        child = sub.add_parser(
            name,
            help=command.HELP,
            description=command.DESCRIPTION,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        command.configure(child)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``redundancy`` console script; returns the exit status."""
    commands = load_commands()
    parser = build_parser(commands)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return commands[args.command].run(args)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # the reader went away (`redundancy demo | head`): not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # no second error when Python flushes stdout
        return 0
    except ValueError as error:
        from redundancy.model import RobotFileError  # loaded by then: the command read a file

        if not isinstance(error, RobotFileError):
            raise
        print(f"redundancy {args.command}: {error}", file=sys.stderr)  # FILE:LINE: KEY: …
        return 2


if __name__ == "__main__":
    sys.exit(main())
