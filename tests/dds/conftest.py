"""Fixtures of the DDS tests: a DDS domain for the session, a namespace per test, child
processes that are always stopped."""

from __future__ import annotations

import itertools
import multiprocessing
import os
from collections.abc import Callable, Iterator
from typing import Any

import pytest

import redundancy.components.config_codec  # noqa: F401  (RedundancyConfig over DDS)
from redundancy.rtc import Clock
from redundancy.rtc.dds import DdsOptions, DdsTransport, DdsUnavailable

DOMAIN = 150 + os.getpid() % 80
"""The session's DDS domain (distinct from ROS 2's default 0; per pid, so that concurrent
sessions on one machine do not meet)."""

_names = itertools.count()
SPAWN = multiprocessing.get_context("spawn")


@pytest.fixture(scope="session")
def domain() -> Iterator[int]:
    """The session's domain, exported to child processes; skips if DDS is unusable here."""
    try:
        probe = DdsTransport(Clock(), DdsOptions(domain_id=DOMAIN))
    except DdsUnavailable as error:
        pytest.skip(f"Cyclone DDS cannot create a participant here: {error}")
    probe.close()
    previous = os.environ.get("REDUNDANCY_DDS_DOMAIN")
    os.environ["REDUNDANCY_DDS_DOMAIN"] = str(DOMAIN)
    yield DOMAIN
    if previous is None:
        os.environ.pop("REDUNDANCY_DDS_DOMAIN", None)
    else:
        os.environ["REDUNDANCY_DDS_DOMAIN"] = previous


@pytest.fixture
def namespace() -> str:
    """A namespace of this test alone."""
    return f"t{os.getpid()}_{next(_names)}"


@pytest.fixture
def transport(domain: int, namespace: str) -> Iterator[DdsTransport]:
    """A transport of the test process (hosting the component ``Tester`` only)."""
    with DdsTransport(
        Clock(), DdsOptions(namespace=namespace, domain_id=domain), local={"Tester"}
    ) as dds:
        yield dds


@pytest.fixture
def child() -> Iterator[Callable[..., Any]]:
    """``child(target, *args)`` starts ``target(*args, ready, stop)`` in a spawned process and
    waits until it is ready; every child is stopped (then killed) at the end of the test."""
    started: list[tuple[Any, Any]] = []

    def start(target: Callable[..., None], *args: Any, timeout_s: float = 60.0) -> Any:
        # a bound for a loaded machine: a spawned child imports numpy, numba, DDS (20 s once ran
        # out at load 15)
        ready, stop = SPAWN.Event(), SPAWN.Event()
        process = SPAWN.Process(target=target, args=(*args, ready, stop), daemon=True)
        process.start()
        started.append((process, stop))
        if not ready.wait(timeout_s):
            raise AssertionError(f"{target.__name__} was not ready within {timeout_s} s")
        return process

    yield start
    for _, stop in started:
        stop.set()
    for process, _ in started:
        process.join(5.0)
        if process.is_alive():
            process.kill()
            process.join(2.0)
