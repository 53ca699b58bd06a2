"""Names of components and ports.

A name is what a system file, a log channel and (later) a DDS topic use to find a component
or a port, so every transport must be able to carry it: letters, digits and underscores,
not starting with a digit (the rule of ROS 2 names). The dot is reserved for
``Component.port``.
"""

from __future__ import annotations

import re
from typing import Any, TypeVar

D = TypeVar("D")

NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def is_valid_name(name: str) -> bool:
    """Whether ``name`` may name a component or a port."""
    return NAME_PATTERN.fullmatch(name) is not None


def check_name(kind: str, name: str) -> str:
    """Return ``name`` if valid, else raise :class:`ValueError` naming the ``kind`` of thing."""
    if not isinstance(name, str) or not is_valid_name(name):
        raise ValueError(
            f"invalid {kind} name {name!r}: expected letters, digits and '_', "
            "not starting with a digit"
        )
    return name


def split_port_path(path: str) -> tuple[str, str]:
    """Split ``'Component.port'`` into ``('Component', 'port')``.

    Raises :class:`ValueError` when ``path`` is not of that form.
    """
    parts = path.split(".")
    if len(parts) != 2 or not all(is_valid_name(p) for p in parts):
        raise ValueError(f"expected 'Component.port', got {path!r}")
    return parts[0], parts[1]


def declared_on(cls: type[Any], kind: type[D]) -> dict[str, D]:
    """The class attributes of ``cls`` and its bases that are ``kind`` instances, by name:
    bases first, each class's in declaration order; a name a subclass redefines with something
    else is dropped (how parameters and ports are declared on a component class)."""
    found: dict[str, D] = {}
    for klass in reversed(cls.__mro__):
        for name, attribute in vars(klass).items():
            if isinstance(attribute, kind):
                found[name] = attribute
            elif name in found:
                del found[name]
    return found


class OwnedPort:
    """What every port (data or service) shares: a checked name and the owning component's."""

    direction: str = ""

    def __init__(self, kind: str, name: str, owner: str) -> None:
        self.name = check_name(kind, name)
        self.owner = owner

    @property
    def full_name(self) -> str:
        """``'Component.port'`` (just ``'port'`` while the port has no owner)."""
        return f"{self.owner}.{self.name}" if self.owner else self.name
