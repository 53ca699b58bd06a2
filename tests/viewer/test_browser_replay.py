"""A replay in a real browser: the page of ``redundancy view --replay`` on a small log."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from redundancy.apps.viewer import ReplaySession, Viewer
from tests.waiting import wait_until

from .browser import PAGE_JS, open_browser, open_page, readout, requires_chromium
from .test_sessions import write_log

pytestmark = requires_chromium


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    yield from open_browser()


def test_a_replay_plays_in_the_page(browser: Any, tmp_path: Path) -> None:
    write_log(tmp_path / "log.mcap", steps=4)
    with Viewer(ReplaySession(tmp_path, playing=False), port=0) as replay:
        page = open_page(browser, replay.url)
        assert "Replay time [s]" in page.evaluate(PAGE_JS)["labels"]
        assert page.get_by_role("button", name="Select mode").is_disabled()
        assert page.get_by_label("Teleoperate hands", exact=True).is_disabled()
        replay.session.seek(1.2)
        wait_until(lambda: readout(page, "Phase").startswith("[1] CP DUAL"), what="the phase")
        page.close()
        wait_until(lambda: not replay.server.get_clients(), what="the page to disconnect")
