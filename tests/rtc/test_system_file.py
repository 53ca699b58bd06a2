"""Shape checks of the system file (parse_system / read_system_file)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from redundancy.rtc import ConnectorPolicy, SystemFileError, parse_system, read_system_file

from .conftest import line_of

SystemFile = Callable[[str], Path]

VALID = """
name: demo
description: a counter feeding two collectors
components:
  - name: counter
    type: Counter
    config:
      start: 5
  - name: left
    type: Collector
  - name: right
    type: Collector
data_connections:
  - from: counter.count_out
    to: left.value_in
  - from: counter.count_out
    to: [right.value_in]
    policy: fifo
    length: 4
execution:
  period_s: 1e-3
  context: realtime
  order: [right, counter, left]
"""


def test_a_valid_file_is_parsed(system_file: SystemFile) -> None:
    path = system_file(VALID)
    description = read_system_file(path)
    assert description.name == "demo"
    assert [c.name for c in description.components] == ["counter", "left", "right"]
    counter = description.components[0]
    assert counter.type_name == "Counter"
    assert counter.config == {"start": 5}
    assert counter.config_locations["start"].line == line_of(path, "start: 5")
    first, second = description.data_connections
    assert str(first.source) == "counter.count_out"
    assert [str(t) for t in first.targets] == ["left.value_in"]
    assert first.policy is None
    assert second.policy == ConnectorPolicy.fifo(4)
    assert description.period_s == 0.001  # "1e-3" is a float, not a string
    assert description.context == "realtime"
    assert description.order == ("right", "counter", "left")
    assert description.transport == "inproc"


def test_defaults_without_execution_section() -> None:
    description = parse_system("components:\n  - {name: a, type: Counter}\n", "inline.yaml")
    assert description.order == ("a",)
    assert description.period_s == 0.001
    assert description.context == "stepped"
    assert description.name == "inline"


def _error(path: Path) -> SystemFileError:
    with pytest.raises(SystemFileError) as caught:
        read_system_file(path)
    return caught.value


@pytest.mark.parametrize(
    ("text", "marker", "expected"),
    [
        (
            """
            components:
              - name: a
                type: Counter
                colour: red
            """,
            "colour",
            "unknown key 'colour' in a component entry: expected one of name, type, config",
        ),
        (
            """
            components:
              - name: a
            """,
            "- name: a",
            "a component entry misses the key 'type'",
        ),
        (
            """
            components:
              - name: a
                type: Counter
              - name: a
                type: Collector
            """,
            ("- name: a", 2),
            "duplicate component name 'a' (first at line 2)",
        ),
        (
            """
            components:
              - name: my.counter
                type: Counter
            """,
            "my.counter",
            "invalid component name 'my.counter'",
        ),
        (
            """
            components:
              - name: a
                type: 42
            """,
            "type: 42",
            "expected component type (a string), got int '42'",
        ),
        (
            """
            components: {a: Counter}
            """,
            "components:",
            "expected 'components' (a list), got a mapping",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            data_connections:
              - from: a.count_out
                to: b.value_in
            """,
            "to: b.value_in",
            "unknown component 'b' in 'to' 'b.value_in' (components: a)",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            data_connections:
              - from: a-count_out
                to: a.value_in
            """,
            "from: a-count_out",
            "expected 'from' as 'Component.port', got 'a-count_out'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            data_connections:
              - from: a.count_out
                to: a.value_in
                policy: lifo
            """,
            "policy: lifo",
            "unknown policy 'lifo': expected one of newest, fifo",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            data_connections:
              - from: a.count_out
                to: a.value_in
                policy: fifo
                length: 0
            """,
            "length: 0",
            "expected 'length' as an integer ≥ 1, got int '0'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            data_connections:
              - from: a.count_out
                to: a.value_in
                length: 3
            """,
            "length: 3",
            "'length' needs 'policy: fifo'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            service_connections:
              - consumer: a.calc
            """,
            "consumer: a.calc",
            "a service connection misses the key 'provider'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
              - {name: b, type: Counter}
            execution:
              order: [a, c]
            """,
            "order:",
            "unknown component 'c' in 'order'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
              - {name: b, type: Counter}
            execution:
              order: [a]
            """,
            "order:",
            "'order' must list every component once; missing: b",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            execution:
              order: [a, a]
            """,
            "order:",
            "component 'a' appears twice in 'order'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            execution:
              period_s: -0.001
            """,
            "period_s",
            "expected 'period_s' as a positive number of seconds, got float '-0.001'",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            execution:
              context: wallclock
            """,
            "context",
            "unknown context 'wallclock': expected one of stepped, realtime",
        ),
        (
            """
            components:
              - {name: a, type: Counter}
            components:
              - {name: b, type: Counter}
            """,
            ("components:", 2),
            "duplicate key 'components' in the system file (first at line 1)",
        ),
        (
            """
            component:
              - {name: a, type: Counter}
            """,
            "component:",
            "unknown key 'component' in the system file",
        ),
        (
            """
            components:
              - name: a
                type: Counter
                config: [start, 1]
            """,
            "config:",
            "expected 'config' of 'a' (a mapping of parameter: value), got a list",
        ),
        (
            """
            components:
              - name: a
                type: [Counter
            """,
            "",
            "YAML syntax error",
        ),
    ],
)
def test_shape_errors_name_file_line_and_expectation(
    system_file: SystemFile, text: str, marker: str | tuple[str, int], expected: str
) -> None:
    path = system_file(text)
    error = _error(path)
    assert expected in str(error)
    assert error.location is not None
    assert error.location.file == str(path)
    if marker:
        needle, occurrence = marker if isinstance(marker, tuple) else (marker, 1)
        line = line_of(path, needle, occurrence)
        assert str(error).startswith(f"{path}:{line}:")


def test_missing_components_and_empty_file(system_file: SystemFile) -> None:
    assert "the system file misses the key 'components'" in str(_error(system_file("name: x\n")))
    error = _error(system_file("\n"))
    assert str(error).startswith(f"{error.location}: empty system file")


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(SystemFileError, match="cannot read system file"):
        read_system_file(tmp_path / "nope.yaml")


PARAMETERS = """
parameters:
  robot: smartpal5
  rate: 2
components:
  - name: counter
    type: Counter
    config:
      start: ${rate}
      label: "robot_${robot}.yaml"
      names: ["${robot}", fixed]
"""


def test_parameters_are_substituted_with_their_defaults_or_given_values() -> None:
    default = parse_system(PARAMETERS)
    assert default.parameters == {"robot": "smartpal5", "rate": 2}
    config = default.components[0].config
    assert config == {"start": 2, "label": "robot_smartpal5.yaml", "names": ["smartpal5", "fixed"]}
    given = parse_system(PARAMETERS, parameters={"robot": "tiago_dual"})
    assert given.components[0].config["names"] == ["tiago_dual", "fixed"]
    assert given.parameters["robot"] == "tiago_dual"


def test_unknown_and_undeclared_parameters_are_errors(system_file: SystemFile) -> None:
    with pytest.raises(SystemFileError, match=r"unknown system parameter 'robott'.*robot, rate"):
        parse_system(PARAMETERS, parameters={"robott": "x"})
    path = system_file(PARAMETERS.replace("${rate}", "${speed}"))
    error = _error(path)
    assert "${speed}: no such system parameter (the file declares: robot, rate)" in str(error)
    assert str(error).startswith(f"{path}:{line_of(path, '${speed}')}:")
    with pytest.raises(SystemFileError, match="expected a single value"):
        parse_system(PARAMETERS.replace("rate: 2", "rate: [1, 2]"))


def test_the_sample_system_takes_the_robot_as_a_parameter() -> None:
    from redundancy.apps.session import SYSTEM_FILE

    description = read_system_file(SYSTEM_FILE, {"robot": "pr2"})
    assert description.parameters == {"robot": "pr2"}
    assert {spec.name: spec.config["robot"] for spec in description.components} == dict.fromkeys(
        ("Simulator", "SmartPalController", "Planner", "TrajectoryCalculation",
         "RedundancySolutionCore"), "pr2"
    )  # fmt: skip
