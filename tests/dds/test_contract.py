"""The written transport contract: :class:`~redundancy.rtc.NetworkTransport` lists what the
distributed apps call, and the DDS transport has every one of those methods with the same
parameters (mypy checks the types; this checks names and parameters at run time)."""

from __future__ import annotations

import inspect

from redundancy.rtc import NetworkTransport, Transport
from redundancy.rtc.dds import DdsTransport

CONTRACT = (
    "open_connector",
    "open_service",
    "hosts",
    "observe",
    "poll",
    "wait",
    "sleep",
    "wake",
    "matched_writers",
    "wait_for_peers",
    "close",
)


def test_the_contract_names_what_the_apps_use() -> None:
    declared = {
        name
        for cls in (NetworkTransport, Transport)
        for name, value in vars(cls).items()
        if callable(value) and not name.startswith("_")
    }
    assert declared == set(CONTRACT)


def test_the_dds_transport_implements_the_contract() -> None:
    for name in CONTRACT:
        declared = inspect.signature(getattr(NetworkTransport, name))
        implemented = inspect.signature(getattr(DdsTransport, name))
        wanted = [p.name for p in declared.parameters.values()]
        have = [p.name for p in implemented.parameters.values()][: len(wanted)]
        assert have == wanted, (name, have, wanted)
        extra = list(implemented.parameters.values())[len(wanted) :]
        assert all(p.default is not inspect.Parameter.empty for p in extra), (name, extra)
