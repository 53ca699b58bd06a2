"""Helpers of the browser tests: Debian's chromium (``/usr/bin/chromium``, installed by
``.ci/run``; never ``playwright install``) with the flags that work headless here, and
page readers that run one script each (Playwright's locators wait on the page's main thread,
which software WebGL keeps busy)."""

from __future__ import annotations

import io
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

FloatArray = npt.NDArray[np.float64]

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
]
WIDTH, HEIGHT = 1400, 900
PAGE_TIMEOUT_MS = 90_000
"""How long a page action may wait [ms]: software WebGL on a fully loaded 2-CPU machine took
more than 20 s to show the panel once (Playwright returns as soon as it is there)."""

requires_chromium = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="Debian's chromium is not installed (.ci/run installs it)"
)
"""Mark of the browser tests: skipped where ``/usr/bin/chromium`` is missing."""


# Playwright's locators wait on the page's busy main thread (software WebGL), so the checks
# that only read the page run one script each.
READOUT_JS = """(text) => {
  for (const label of document.querySelectorAll("label")) {
    if (label.textContent.trim() === text) {
      const row = label.parentElement.parentElement.parentElement;
      const input = row.querySelector("input");
      return input ? input.value : null;
    }
  }
  return null;
}"""
PAGE_JS = """() => ({
  labels: [...document.querySelectorAll("label")].map(e => e.textContent.trim()),
  buttons: [...document.querySelectorAll("button")].map(e => e.textContent.trim()),
  text: document.body.innerText,
})"""


def readout(page: Any, label: str) -> str:
    """The value of the field labelled ``label`` ("" if none): viser gives read-only text
    fields and sliders labels that ``get_by_label`` cannot tie to their inputs."""
    value = page.evaluate(READOUT_JS, label)
    return "" if value is None else str(value)


def image(png: bytes) -> FloatArray:
    import imageio.v3 as iio

    return np.asarray(iio.imread(io.BytesIO(png)), dtype=np.float64)[..., :3]


def open_browser() -> Iterator[Any]:
    """A Playwright chromium context on a fresh profile (a generator for fixtures)."""
    from playwright.sync_api import sync_playwright

    with (
        tempfile.TemporaryDirectory(prefix="viewer-chromium-") as profile,
        sync_playwright() as p,
    ):
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=str(CHROMIUM),
            args=FLAGS,
            headless=True,
            viewport={"width": WIDTH, "height": HEIGHT},
        )
        context.set_default_timeout(PAGE_TIMEOUT_MS)
        yield context
        context.close()


def open_page(context: Any, url: str, requests: list[str] | None = None) -> Any:
    """A page on the viewer at ``url``, loaded (its panel is there), viser's "software WebGL
    rendering" notice hidden; the URL of every request it makes goes to ``requests``."""
    page = context.new_page()
    if requests is not None:
        page.on("request", lambda request: requests.append(request.url))
    page.goto(url)
    page.get_by_role("button", name="Select mode").wait_for(timeout=PAGE_TIMEOUT_MS)
    page.add_style_tag(content=".mantine-Notification-root { display: none !important; }")
    return page
