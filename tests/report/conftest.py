"""A headless Chromium for the report's browser tests, driven by Playwright.

Chromium is Debian's (``apt-get install chromium``; ``.ci/run`` installs it), never a browser
that Playwright downloads. Without one, the browser tests are skipped with one line saying so.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from tests.conftest import chromium_path, missing  # the root conftest (it also writes the summary line)

from actgen.cli import main

ROOT = Path(__file__).resolve().parents[2]
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def pytest_ignore_collect(collection_path, config):
    """Without a Chromium the browser tests are not collected (one summary line says so), unless
    one is required: then they run and fail."""
    if collection_path.name == "test_report_browser.py" and not os.environ.get("ACTGEN_REQUIRE_CHROMIUM") and missing():
        return True
    return None


def _cannot(reason: str) -> None:
    """Skip with one line, or fail where a Chromium is required (``.ci/run`` sets ACTGEN_REQUIRE_CHROMIUM)."""
    if os.environ.get("ACTGEN_REQUIRE_CHROMIUM"):
        pytest.fail(f"browser tests cannot run: {reason} (ACTGEN_REQUIRE_CHROMIUM is set)")
    pytest.skip(f"browser tests not run: {reason}")


@pytest.fixture(scope="module")
def browser():
    """One Chromium per test module, not per session: Playwright's sync API keeps its asyncio loop
    marked running in this thread while it is open, so an in-process ``asyncio.run`` in any later
    test (``actgen serve opcua`` refusing bad options, tests/opcua) would fail with "cannot be
    called from a running event loop". Module scope closes it before another module's tests run."""
    path = chromium_path()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _cannot("the playwright package is not installed (pip install -e '.[test]')")
    if path is None:
        _cannot("no Chromium found (apt-get install chromium, or set ACTGEN_CHROMIUM)")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=path, args=ARGS)
        yield chromium
        chromium.close()


class Page:
    """A report opened in a fresh page, collecting console errors and failed requests."""

    def __init__(self, browser, path: Path):
        self.page = browser.new_page(viewport={"width": 1500, "height": 1000})
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda message: self.errors.append(message.text) if message.type == "error" else None)
        self.page.on("pageerror", lambda error: self.errors.append(str(error)))
        self.page.on("request", lambda request: self.requests.append(request.url))
        self.page.goto(path.resolve().as_uri())

    def nodes(self, view: str, cls: str) -> list[str]:
        return sorted(
            self.page.eval_on_selector_all(
                f'section.view[data-view="{view}"] svg.diagram g.node.{cls}', "els => els.map(e => e.dataset.node)"
            )
        )

    def click(self, view: str, selector: str) -> None:
        self.page.click(f'section.view[data-view="{view}"] {selector}')

    def close(self) -> None:
        assert self.errors == [], self.errors
        assert all(url.startswith(("file:", "data:", "about:")) for url in self.requests), self.requests  # offline
        self.page.close()


@pytest.fixture
def open_report(browser):
    pages: list[Page] = []

    def opener(path: Path) -> Page:
        pages.append(Page(browser, path))
        return pages[-1]

    yield opener
    for page in pages:
        page.close()


def cli(*argv: str) -> int:
    return main([str(a) for a in argv])
