"""The system file: a YAML description of components, connections and execution order.

:func:`read_system_file` (or :func:`parse_system` for a string) checks the file's shape and
returns a :class:`SystemDescription` whose parts remember where they were written, so that
:mod:`redundancy.rtc.system` can report an unknown type, port or parameter at its line.
Every error is a :class:`~redundancy.rtc.errors.SystemFileError` starting with
``file:line:column:``. The format is documented in ``docs/rtc.md``.

Numbers such as ``1e-3`` are read as floats (plain YAML 1.1 would read a string).

**Parameters.** A top-level ``parameters:`` mapping declares the file's own parameters with their
defaults (``parameters: {robot: smartpal5}``); a component's config value ``${robot}`` (the
whole string) takes the parameter's value, ``"file_${robot}.yaml"`` has it substituted as text.
The reader of the file may set them (:func:`read_system_file` ``parameters=``; ``redundancy run
--robot``); an unknown name, or a ``${name}`` no parameter declares, is an error at its line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from redundancy._yaml import Loader as _Loader
from redundancy.rtc.errors import SourceLocation, SystemFileError
from redundancy.rtc.naming import is_valid_name
from redundancy.rtc.ports import DEFAULT_FIFO_LENGTH, POLICY_KINDS, ConnectorPolicy

ContextKind = Literal["stepped", "realtime"]
CONTEXT_KINDS: tuple[ContextKind, ...] = ("stepped", "realtime")
DEFAULT_PERIOD_S = 0.001

_STR = "tag:yaml.org,2002:str"


@dataclass(frozen=True, slots=True)
class PortRef:
    """``Component.port`` as written in the file."""

    component: str
    port: str
    location: SourceLocation

    def __str__(self) -> str:
        return f"{self.component}.{self.port}"


@dataclass(frozen=True, slots=True)
class ComponentSpec:
    """One entry of ``components:``; ``config_locations`` holds each parameter value's place."""

    name: str
    type_name: str
    config: dict[str, Any]
    location: SourceLocation
    type_location: SourceLocation
    config_locations: dict[str, SourceLocation] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class DataConnectionSpec:
    """One entry of ``data_connections:``; ``policy`` ``None`` keeps the in-port's own."""

    source: PortRef
    targets: tuple[PortRef, ...]
    policy: ConnectorPolicy | None
    location: SourceLocation


@dataclass(frozen=True, slots=True)
class ServiceConnectionSpec:
    """One entry of ``service_connections:``."""

    consumer: PortRef
    provider: PortRef
    location: SourceLocation


@dataclass(frozen=True, slots=True)
class SystemDescription:
    """A parsed system file.

    Attributes:
        order: the execution order, component names (every component exactly once).
        period_s: the execution period, seconds.
        context: ``"stepped"`` (simulated time, as fast as possible) or ``"realtime"``.
    """

    file: str
    name: str
    components: tuple[ComponentSpec, ...]
    data_connections: tuple[DataConnectionSpec, ...]
    service_connections: tuple[ServiceConnectionSpec, ...]
    order: tuple[str, ...]
    period_s: float
    context: ContextKind
    transport: str
    transport_location: SourceLocation | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    """The file's parameters with the values they were read with (defaults or given)."""


_Entries = dict[str, tuple[yaml.Node, yaml.Node]]


class _Reader:
    """Walks the composed YAML node tree, checking shapes and remembering positions."""

    def __init__(self, loader: _Loader, file: str) -> None:
        self.loader = loader
        self.file = file

    def at(self, node: yaml.Node) -> SourceLocation:
        mark = node.start_mark
        return SourceLocation(self.file, mark.line + 1, mark.column + 1)

    def error(self, node: yaml.Node, message: str) -> SystemFileError:
        return SystemFileError(message, self.at(node))

    @staticmethod
    def describe(node: yaml.Node) -> str:
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        kind = str(node.tag).rsplit(":", 1)[-1]
        return f"{kind} {node.value!r}"

    def mapping(
        self, node: yaml.Node, what: str, required: tuple[str, ...], optional: tuple[str, ...]
    ) -> _Entries:
        if not isinstance(node, yaml.MappingNode):
            raise self.error(node, f"expected {what} (a mapping), got {self.describe(node)}")
        allowed = (*required, *optional)
        entries: _Entries = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if not isinstance(key, str) or key not in allowed:
                raise self.error(
                    key_node,
                    f"unknown key {key!r} in {what}: expected one of {', '.join(allowed)}",
                )
            if key in entries:
                first = self.at(entries[key][0]).line
                raise self.error(
                    key_node, f"duplicate key {key!r} in {what} (first at line {first})"
                )
            entries[key] = (key_node, value_node)
        for key in required:
            if key not in entries:
                raise self.error(node, f"{what} misses the key {key!r}")
        return entries

    def sequence(self, node: yaml.Node, what: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.error(node, f"expected {what} (a list), got {self.describe(node)}")
        return list(node.value)

    def string(self, node: yaml.Node, what: str) -> str:
        if not (isinstance(node, yaml.ScalarNode) and node.tag == _STR and node.value):
            raise self.error(node, f"expected {what} (a string), got {self.describe(node)}")
        return str(node.value)

    def name(self, node: yaml.Node, what: str) -> str:
        text = self.string(node, what)
        if not is_valid_name(text):
            raise self.error(
                node,
                f"invalid {what} {text!r}: expected letters, digits and '_', "
                "not starting with a digit",
            )
        return text

    def value(self, node: yaml.Node) -> Any:
        return self.loader.construct_object(node, deep=True)

    def port_ref(self, node: yaml.Node, what: str, components: dict[str, ComponentSpec]) -> PortRef:
        text = self.string(node, f"{what} 'Component.port'")
        parts = text.split(".")
        if len(parts) != 2 or not all(is_valid_name(p) for p in parts):
            raise self.error(node, f"expected {what} as 'Component.port', got {text!r}")
        if parts[0] not in components:
            known = ", ".join(components) or "none"
            raise self.error(
                node, f"unknown component {parts[0]!r} in {what} {text!r} (components: {known})"
            )
        return PortRef(parts[0], parts[1], self.at(node))


def _components(reader: _Reader, node: yaml.Node) -> dict[str, ComponentSpec]:
    specs: dict[str, ComponentSpec] = {}
    for item in reader.sequence(node, "'components'"):
        entries = reader.mapping(item, "a component entry", ("name", "type"), ("config",))
        name_node = entries["name"][1]
        name = reader.name(name_node, "component name")
        if name in specs:
            first = specs[name].location.line
            raise reader.error(
                name_node, f"duplicate component name {name!r} (first at line {first})"
            )
        type_node = entries["type"][1]
        type_name = reader.string(type_node, "component type")
        config: dict[str, Any] = {}
        config_locations: dict[str, SourceLocation] = {}
        if "config" in entries:
            config_node = entries["config"][1]
            if not isinstance(config_node, yaml.MappingNode):
                raise reader.error(
                    config_node,
                    f"expected 'config' of {name!r} (a mapping of parameter: value), "
                    f"got {reader.describe(config_node)}",
                )
            for key_node, value_node in config_node.value:
                key = reader.string(key_node, "parameter name")
                if key in config:
                    raise reader.error(
                        key_node, f"duplicate parameter {key!r} in config of {name!r}"
                    )
                config[key] = reader.value(value_node)
                config_locations[key] = reader.at(value_node)
        specs[name] = ComponentSpec(
            name, type_name, config, reader.at(item), reader.at(type_node), config_locations
        )
    return specs


def _policy(reader: _Reader, entries: _Entries) -> ConnectorPolicy | None:
    if "policy" not in entries:
        if "length" in entries:
            raise reader.error(entries["length"][0], "'length' needs 'policy: fifo'")
        return None
    policy_node = entries["policy"][1]
    kind = reader.string(policy_node, "policy")
    if kind not in POLICY_KINDS:
        raise reader.error(
            policy_node, f"unknown policy {kind!r}: expected one of {', '.join(POLICY_KINDS)}"
        )
    if kind == "newest":
        if "length" in entries:
            raise reader.error(entries["length"][0], "policy 'newest' takes no 'length'")
        return ConnectorPolicy("newest")
    if "length" not in entries:
        return ConnectorPolicy.fifo(DEFAULT_FIFO_LENGTH)
    length_node = entries["length"][1]
    length = reader.value(length_node)
    if isinstance(length, bool) or not isinstance(length, int) or length < 1:
        raise reader.error(
            length_node, f"expected 'length' as an integer ≥ 1, got {reader.describe(length_node)}"
        )
    return ConnectorPolicy.fifo(length)


def _data_connections(
    reader: _Reader, node: yaml.Node, components: dict[str, ComponentSpec]
) -> list[DataConnectionSpec]:
    connections = []
    for item in reader.sequence(node, "'data_connections'"):
        entries = reader.mapping(item, "a data connection", ("from", "to"), ("policy", "length"))
        source = reader.port_ref(entries["from"][1], "'from'", components)
        to_node = entries["to"][1]
        to_nodes = (
            reader.sequence(to_node, "'to'")
            if isinstance(to_node, yaml.SequenceNode)
            else [to_node]
        )
        if not to_nodes:
            raise reader.error(to_node, "expected at least one 'to' port")
        targets = tuple(reader.port_ref(n, "'to'", components) for n in to_nodes)
        connections.append(
            DataConnectionSpec(source, targets, _policy(reader, entries), reader.at(item))
        )
    return connections


def _service_connections(
    reader: _Reader, node: yaml.Node, components: dict[str, ComponentSpec]
) -> list[ServiceConnectionSpec]:
    connections = []
    for item in reader.sequence(node, "'service_connections'"):
        entries = reader.mapping(item, "a service connection", ("consumer", "provider"), ())
        consumer = reader.port_ref(entries["consumer"][1], "'consumer'", components)
        provider = reader.port_ref(entries["provider"][1], "'provider'", components)
        connections.append(ServiceConnectionSpec(consumer, provider, reader.at(item)))
    return connections


def _execution(
    reader: _Reader, node: yaml.Node, components: dict[str, ComponentSpec]
) -> tuple[tuple[str, ...], float, ContextKind]:
    entries = reader.mapping(node, "'execution'", (), ("period_s", "order", "context"))
    period_s = DEFAULT_PERIOD_S
    if "period_s" in entries:
        period_node = entries["period_s"][1]
        value = reader.value(period_node)
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise reader.error(
                period_node,
                "expected 'period_s' as a positive number of seconds, "
                f"got {reader.describe(period_node)}",
            )
        period_s = float(value)
    context: ContextKind = "stepped"
    if "context" in entries:
        context_node = entries["context"][1]
        text = reader.string(context_node, "'context'")
        if text not in CONTEXT_KINDS:
            raise reader.error(
                context_node,
                f"unknown context {text!r}: expected one of {', '.join(CONTEXT_KINDS)}",
            )
        context = "realtime" if text == "realtime" else "stepped"
    order: tuple[str, ...] = tuple(components)
    if "order" in entries:
        order_node = entries["order"][1]
        names: list[str] = []
        for name_node in reader.sequence(order_node, "'order' (component names)"):
            name = reader.string(name_node, "component name in 'order'")
            if name not in components:
                raise reader.error(name_node, f"unknown component {name!r} in 'order'")
            if name in names:
                raise reader.error(name_node, f"component {name!r} appears twice in 'order'")
            names.append(name)
        missing = [name for name in components if name not in names]
        if missing:
            raise reader.error(
                order_node, f"'order' must list every component once; missing: {', '.join(missing)}"
            )
        order = tuple(names)
    return order, period_s, context


_REFERENCE = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}")


def _parameters(reader: _Reader, node: yaml.Node | None, given: dict[str, Any]) -> dict[str, Any]:
    """The declared parameters (defaults from ``node``) overridden by ``given``."""
    values: dict[str, Any] = {}
    if node is not None:
        if not isinstance(node, yaml.MappingNode):
            raise reader.error(
                node,
                f"expected 'parameters' (a mapping of name: default), got {reader.describe(node)}",
            )
        for key_node, value_node in node.value:
            name = reader.name(key_node, "parameter name")
            value = reader.value(value_node)
            if isinstance(value, dict | list):
                raise reader.error(value_node, f"parameter {name!r}: expected a single value")
            values[name] = value
    unknown = sorted(set(given) - set(values))
    if unknown:
        known = ", ".join(values) or "none"
        where = reader.at(node) if node is not None else SourceLocation(reader.file, 1, 1)
        raise SystemFileError(
            f"unknown system parameter {unknown[0]!r} (the file declares: {known})", where
        )
    values.update(given)
    return values


def _substitute(value: Any, parameters: dict[str, Any], location: SourceLocation) -> Any:
    """``value`` with its ``${name}`` references replaced (recursively in lists and maps)."""
    if isinstance(value, list):
        return [_substitute(v, parameters, location) for v in value]
    if isinstance(value, dict):
        return {k: _substitute(v, parameters, location) for k, v in value.items()}
    if not isinstance(value, str) or "${" not in value:
        return value
    for name in _REFERENCE.findall(value):
        if name not in parameters:
            known = ", ".join(parameters) or "none"
            raise SystemFileError(
                f"${{{name}}}: no such system parameter (the file declares: {known})", location
            )
    whole = _REFERENCE.fullmatch(value)
    if whole is not None:
        return parameters[whole.group(1)]
    return _REFERENCE.sub(lambda m: str(parameters[m.group(1)]), value)


_OPTIONAL_TOP_KEYS = (
    "name",
    "parameters",
    "description",
    "transport",
    "data_connections",
    "service_connections",
    "execution",
)


def parse_system(
    text: str, file: str = "<string>", parameters: dict[str, Any] | None = None
) -> SystemDescription:
    """Parse the text of a system file; ``file`` names it in error messages; ``parameters``
    set the file's declared parameters (the others keep their defaults)."""
    loader = _Loader(text)
    try:
        try:
            root = loader.get_single_node()
        except yaml.MarkedYAMLError as error:
            mark = error.problem_mark or error.context_mark
            where = SourceLocation(file, mark.line + 1, mark.column + 1) if mark else None
            raise SystemFileError(
                f"YAML syntax error: {error.problem or error.context}", where
            ) from None
        if root is None:
            raise SystemFileError(
                "empty system file: expected a mapping with 'components'",
                SourceLocation(file, 1, 1),
            )
        reader = _Reader(loader, file)
        entries = reader.mapping(root, "the system file", ("components",), _OPTIONAL_TOP_KEYS)
        declared = entries["parameters"][1] if "parameters" in entries else None
        values = _parameters(reader, declared, dict(parameters or {}))
        components = _components(reader, entries["components"][1])
        for spec in components.values():
            for key, value in spec.config.items():
                where = spec.config_locations.get(key, spec.location)
                spec.config[key] = _substitute(value, values, where)
        data = (
            _data_connections(reader, entries["data_connections"][1], components)
            if "data_connections" in entries
            else []
        )
        services = (
            _service_connections(reader, entries["service_connections"][1], components)
            if "service_connections" in entries
            else []
        )
        order, period_s, context = (
            _execution(reader, entries["execution"][1], components)
            if "execution" in entries
            else (tuple(components), DEFAULT_PERIOD_S, "stepped")
        )
        name = Path(file).stem if not file.startswith("<") else "system"
        if "name" in entries:
            name = reader.string(entries["name"][1], "'name'")
        if "description" in entries:
            reader.string(entries["description"][1], "'description'")
        transport, transport_location = "inproc", None
        if "transport" in entries:
            transport_node = entries["transport"][1]
            transport = reader.string(transport_node, "'transport'")
            transport_location = reader.at(transport_node)
        return SystemDescription(
            file=file,
            name=name,
            components=tuple(components.values()),
            data_connections=tuple(data),
            service_connections=tuple(services),
            order=order,
            period_s=period_s,
            context=context,
            transport=transport,
            transport_location=transport_location,
            parameters=values,
        )
    finally:
        loader.dispose()


def read_system_file(
    path: str | Path, parameters: dict[str, Any] | None = None
) -> SystemDescription:
    """Read and parse the system file at ``path`` (``parameters``: see :func:`parse_system`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise SystemFileError(f"cannot read system file {str(path)!r}: {error.strerror}") from None
    return parse_system(text, str(path), parameters)
