"""Reading a robot file (format 1, ``shared/spec/robot-file.md``): YAML with line numbers,
checked against the shipped JSON Schema (``data/robot-file.schema.json``).

Every problem is a :class:`RobotFileError` naming the file, the line and the key (a dotted
path such as ``arms.right.hand``). :func:`read_robot_file` returns the document and a
:class:`Locations` map from key paths to lines, so that the checks made later against the
URDF (:mod:`redundancy.model.description`) report their problems the same way.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import jsonschema  # type: ignore[import-untyped]
import yaml

from redundancy._yaml import Loader

__all__ = ["SCHEMA_PATH", "Locations", "RobotFileError", "read_robot_file", "robot_file_schema"]

SCHEMA_PATH = Path(__file__).parent / "data" / "robot-file.schema.json"

KeyPath = tuple[str | int, ...]


def key_name(path: Sequence[str | int]) -> str:
    """``("arms", "right", "joints", 2)`` → ``arms.right.joints[2]``; ``()`` → ``(document)``."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(document)"


class RobotFileError(ValueError):
    """A robot file that cannot be used: ``file``, ``line`` (1-based, 0 when unknown), ``key``
    (dotted path) and ``problem``."""

    def __init__(self, file: Path | str, line: int, key: str, problem: str) -> None:
        self.file = Path(file)
        self.line = line
        self.key = key
        self.problem = problem
        super().__init__(f"{self.file}:{line}: {key}: {problem}")


@dataclass(frozen=True)
class Locations:
    """Lines of the keys and items of a robot file, to name them in errors."""

    file: Path
    lines: dict[KeyPath, int]

    def line(self, path: Sequence[str | int]) -> int:
        """The line of ``path``, or of its nearest enclosing key that has one."""
        p = tuple(path)
        while p and p not in self.lines:
            p = p[:-1]
        return self.lines.get(p, 1)

    def error(self, path: Sequence[str | int], problem: str) -> RobotFileError:
        return RobotFileError(self.file, self.line(path), key_name(path), problem)


def _marks(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int], file: Path) -> None:
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for key_node, value_node in node.value:
            key = str(key_node.value)
            here = (*path, key)
            if key in seen:
                raise RobotFileError(
                    file, key_node.start_mark.line + 1, key_name(here), "duplicate key"
                )
            seen.add(key)
            lines[here] = key_node.start_mark.line + 1
            _marks(value_node, here, lines, file)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines[(*path, i)] = item.start_mark.line + 1
            _marks(item, (*path, i), lines, file)


@cache
def robot_file_schema() -> dict[str, Any]:
    """The JSON Schema of format 1 (with this library's extensions)."""
    schema: dict[str, Any] = json.loads(SCHEMA_PATH.read_text())
    return schema


def _schema_error(error: jsonschema.ValidationError, where: Locations) -> RobotFileError:
    path: list[str | int] = list(error.absolute_path)
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        allowed = set(error.schema.get("properties", {}))
        extra = sorted(str(k) for k in error.instance if k not in allowed)
        if extra:
            known = ", ".join(sorted(allowed))
            return where.error([*path, extra[0]], f"unknown key (allowed: {known})")
    if error.validator == "required" and isinstance(error.validator_value, list):
        missing = [k for k in error.validator_value if k not in error.instance]
        if missing:
            return where.error([*path, missing[0]], "required key is missing")
    return where.error(path, error.message)


def read_robot_file(path: Path) -> tuple[dict[str, Any], Locations]:
    """Parse and schema-check the robot file at ``path``: (document, locations)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise RobotFileError(path, 0, "(document)", f"cannot read the file: {exc}") from None
    lines: dict[KeyPath, int] = {}
    try:
        node = yaml.compose(text, Loader=Loader)
        if node is not None:
            lines[()] = node.start_mark.line + 1
            _marks(node, (), lines, path)
        doc = yaml.load(text, Loader=Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 0
        raise RobotFileError(path, line, "(document)", f"not valid YAML: {exc.problem}") from None
    where = Locations(path, lines)
    if not isinstance(doc, dict):
        raise where.error((), "a robot file is a mapping of keys (format, name, urdf, arms, …)")
    validator = jsonschema.Draft202012Validator(robot_file_schema())
    errors = sorted(
        validator.iter_errors(doc),
        key=lambda e: (where.line(list(e.absolute_path)), key_name(list(e.absolute_path))),
    )
    if errors:
        first = list(errors[0].absolute_path)
        deeper = [e for e in errors if list(e.absolute_path)[: len(first)] == first]
        raise _schema_error(max(deeper, key=lambda e: len(e.absolute_path)), where)
    return doc, where
