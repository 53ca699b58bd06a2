"""A restored service-state file that is corrupt or hostile is refused as a whole: the core
starts with the defaults and says so (a warning naming the file)."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import pytest

from redundancy.components.core_component import RedundancySolutionCoreComponent
from redundancy.core import RedundancySolutionCore

NAME = "RedundancySolutionCore"


def _saved_state() -> dict[str, Any]:
    core = RedundancySolutionCore()
    assert core.select_mode(1, 0, False).id == 0
    return {**core.service_state(), "config_calls": 3}


def _hostile(change: dict[str, Any]) -> str:
    return json.dumps({**_saved_state(), **change})


GOOD = _saved_state()
OFFSET = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1e300]]
CORRUPT = {
    "truncated": json.dumps(GOOD)[:-20],
    "binary": "\x00\xff\x13garbage",
    "a list": "[1, 2, 3]",
    "nested too deep": "[" * 100_000 + "]" * 100_000,
    "larger than 1 MB": json.dumps({**GOOD, "padding": "x" * (1 << 20)}),
    "mode 99": _hostile({"mode": 99}),
    "mode 1e300": _hostile({"mode": 1e300}),
    "mode Infinity": _hostile({"mode": float("inf")}),
    "a string type": _hostile({"type": "LEFT"}),
    "O NaN": _hostile({"original_frame": [float("nan"), 0.0, 0.0]}),
    "O 1e300 m away": _hostile({"original_frame": [1e300, 0.0, 0.0]}),
    "O 2 km away": _hostile({"original_frame": [2000.0, 0.0, 0.0]}),
    "an offset 1e300 mm long": _hostile({"offsets": [OFFSET, OFFSET]}),
    "a non-rigid offset": _hostile({"offsets": [[[2.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]] * 2}),
    "limits lower > upper": _hostile(
        {"limits": {**GOOD["limits"], "vehicleX": {"upper": -1.0, "lower": 1.0}}}
    ),
    "limits of the wrong type": _hostile({"limits": [1, 2]}),
    "mask of the wrong type": _hostile({"redundancy": "all"}),
    "a missing key": json.dumps({k: v for k, v in GOOD.items() if k != "offsets"}),
}


@pytest.mark.parametrize("content", list(CORRUPT.values()), ids=list(CORRUPT))
def test_a_corrupt_or_hostile_state_file_is_refused(
    tmp_path: Path, content: str, caplog: pytest.LogCaptureFixture
) -> None:
    path = tmp_path / "core.state.json"
    path.write_text(content, encoding="utf-8")
    component = RedundancySolutionCoreComponent(NAME)
    component.configure({"state_file": str(path), "warm_up": False})
    with caplog.at_level(logging.WARNING):
        component.initialize()  # never raises
    defaults = {**RedundancySolutionCore().service_state(), "config_calls": 0}
    assert component.core.service_state() == defaults
    warnings = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert any(str(path) in w and "starting with the defaults" in w for w in warnings), warnings


def test_the_good_state_file_is_restored(tmp_path: Path) -> None:
    path = tmp_path / "core.state.json"
    path.write_text(json.dumps(GOOD), encoding="utf-8")
    component = RedundancySolutionCoreComponent(NAME)
    component.configure({"state_file": str(path), "warm_up": False})
    component.initialize()
    assert component.core.service_state() == GOOD
