"""Reading a scenario file: YAML → plain data, with the file position of every value and key.

:func:`read_located` composes the YAML node tree (PyYAML's safe constructors, plus ``1e-3`` read
as a float as in the system files) and returns the data together with a :class:`Locations` map
from a *path* (the tuple of mapping keys and list indices that leads to a value, as
``jsonschema`` reports it in ``error.absolute_path``) to the places where that value and its key
were written. Duplicate keys, which plain YAML would silently overwrite, and YAML syntax errors
are :class:`ScenarioError` problems at their line and column.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml

from .._yaml import Loader as _Loader
from ..rtc.errors import SourceLocation

__all__ = ["DocPath", "Locations", "Problem", "ScenarioError", "iter_numbers", "read_located"]

DocPath = tuple[str | int, ...]
"""Where a value sits in the document: mapping keys and list indices from the root."""


@dataclass(frozen=True, slots=True)
class Problem:
    """One thing wrong with a scenario file: where, and what was found versus expected."""

    location: SourceLocation | None
    message: str

    def __str__(self) -> str:
        return f"{self.location}: {self.message}" if self.location else self.message


class ScenarioError(ValueError):
    """A scenario file that cannot be played. ``problems`` lists every problem found, sorted by
    position; the message has one ``file:line:column: what was found, what was expected`` line
    per problem."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        def key(p: Problem) -> tuple[int, int]:
            return (p.location.line, p.location.column) if p.location else (0, 0)

        self.problems: tuple[Problem, ...] = tuple(sorted(problems, key=key))
        super().__init__("\n".join(str(p) for p in self.problems))


@dataclass
class Locations:
    """File positions of the values and keys of a document, by :data:`DocPath`."""

    file: str
    values: dict[DocPath, SourceLocation] = field(default_factory=dict)
    keys: dict[DocPath, SourceLocation] = field(default_factory=dict)

    def value(self, path: Iterable[str | int]) -> SourceLocation | None:
        """Where the value at ``path`` starts; the nearest enclosing value if it is not there
        (a missing key is reported at its mapping)."""
        p = tuple(path)
        while p not in self.values and p:
            p = p[:-1]
        return self.values.get(p)

    def key(self, path: Iterable[str | int]) -> SourceLocation | None:
        """Where the key of the mapping entry at ``path`` was written (else its value)."""
        p = tuple(path)
        return self.keys.get(p) or self.value(p)


def _at(file: str, node: yaml.Node) -> SourceLocation:
    mark = node.start_mark
    return SourceLocation(file, mark.line + 1, mark.column + 1)


def _walk(
    loader: _Loader, node: yaml.Node, path: DocPath, locs: Locations, problems: list[Problem]
) -> Any:
    locs.values[path] = _at(locs.file, node)
    if isinstance(node, yaml.MappingNode):
        explicit = sum(1 for k, _ in node.value if k.tag != "tag:yaml.org,2002:merge")
        loader.flatten_mapping(node)  # YAML merge keys (<<: *anchor): merged entries first
        n_merged = len(node.value) - explicit
        out: dict[Any, Any] = {}
        given: set[Any] = set()  # keys written explicitly (merged ones may be overridden)
        for k, (key_node, value_node) in enumerate(node.value):
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, str | int) or isinstance(key, bool):
                problems.append(
                    Problem(_at(locs.file, key_node), f"expected a text key, got {key!r}")
                )
                continue
            if k >= n_merged and key in given:
                problems.append(
                    Problem(
                        _at(locs.file, key_node),
                        f"duplicate key {key!r} (first given at line "
                        f"{locs.keys[(*path, key)].line}): each key may appear once",
                    )
                )
                continue
            if k >= n_merged:
                given.add(key)
            locs.keys[(*path, key)] = _at(locs.file, key_node)
            out[key] = _walk(loader, value_node, (*path, key), locs, problems)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [
            _walk(loader, item, (*path, i), locs, problems) for i, item in enumerate(node.value)
        ]
    return loader.construct_object(node, deep=True)


def read_located(text: str, file: str) -> tuple[Any, Locations]:
    """Parse the YAML ``text`` (read from ``file``, which names it in messages) into plain data
    (dicts, lists, str, int, float, bool, None) and the positions of its values and keys.

    Raises :class:`ScenarioError` on YAML syntax errors, duplicate keys and non-text keys."""
    locs = Locations(file)
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = SourceLocation(file, mark.line + 1, mark.column + 1) if mark else None
        what = error.problem or str(error)
        raise ScenarioError([Problem(where, f"YAML syntax error: {what}")]) from None
    except yaml.YAMLError as error:
        raise ScenarioError([Problem(SourceLocation(file, 1, 1), f"YAML error: {error}")]) from None
    finally:
        loader.dispose()
    if root is None:
        raise ScenarioError([Problem(SourceLocation(file, 1, 1), "empty file: expected a mapping")])
    problems: list[Problem] = []
    data = _walk(loader, root, (), locs, problems)
    if problems:
        raise ScenarioError(problems)
    return data, locs


def iter_numbers(data: Any, path: DocPath = ()) -> Iterator[tuple[DocPath, float]]:
    """Every float in ``data`` with its path (to find NaN and infinities)."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield from iter_numbers(value, (*path, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from iter_numbers(value, (*path, i))
    elif isinstance(data, float):
        yield path, data
