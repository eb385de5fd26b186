"""Fixtures every test folder may use: the shipped model library, loaded once per session."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from actgen.library import Library

SHIPPED_MODELS = Path(__file__).resolve().parents[1] / "activity_models"


@pytest.fixture(autouse=True)
def _no_link_tokens_from_the_developers_environment(monkeypatch):
    """ACTGEN_ROBOT_TOKEN / ACTGEN_CELL_TOKEN in a developer's shell would change generated code."""
    monkeypatch.delenv("ACTGEN_ROBOT_TOKEN", raising=False)
    monkeypatch.delenv("ACTGEN_CELL_TOKEN", raising=False)


@pytest.fixture(scope="session")
def _session_cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("actgen-cache")


@pytest.fixture(autouse=True)
def _cache_inside_the_test_run(monkeypatch, _session_cache):
    """actgen's cache of loaded files goes to the test run's own folder, never the user's home."""
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(_session_cache))
    monkeypatch.delenv("ACTGEN_CACHE", raising=False)


@pytest.fixture(scope="session")
def shipped_library() -> Library:
    """The shipped library, checked clean (tests must not change it: models are immutable)."""
    library = Library.load(SHIPPED_MODELS)
    library.raise_for_errors()
    return library


def _shared_group(item: pytest.Item) -> str | None:
    """Where the widest fixture ``item`` shares with other tests lives (a module or folder), if that
    fixture outlives one test and is not the root's: the tests sharing it are one xdist group."""
    widest: tuple[int, str] | None = None
    for definitions in item._fixtureinfo.name2fixturedefs.values():  # noqa: SLF001 - pytest has no public view
        for definition in definitions:
            rank = _SCOPES.get(definition.scope, 0)
            if rank and definition.baseid not in _EVERYWHERE and (widest is None or rank > widest[0]):
                widest = (rank, definition.baseid)
    return widest[1] if widest else None


_SCOPES = {"module": 1, "package": 2, "session": 3}
_EVERYWHERE = ("", "tests")  # this file's fixtures (and plugins'): every test has them, each worker makes them


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under ``-n 2 --dist loadgroup`` (pyproject's pytest options) the tests that share a module- or
    folder-wide fixture (one pybullet run, one server process, one Chromium, one CAD batch) run on
    one worker, so each such fixture is made once, as in a serial run; all other tests are spread."""
    for item in items:
        group = _shared_group(item)
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))


def chromium_path() -> str | None:
    """The Chromium of the report's browser tests (tests/report): $ACTGEN_CHROMIUM, else the PATH's."""
    found = os.environ.get("ACTGEN_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    return found if found and os.access(found, os.X_OK) else None


def missing() -> str | None:
    """Why the browser tests cannot run here, or None."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the playwright package is not installed (pip install -e '.[test]')"
    if chromium_path() is None:
        return "no Chromium found (apt-get install chromium, or set ACTGEN_CHROMIUM)"
    return None


def pytest_terminal_summary(terminalreporter):
    """One line when the browser tests (tests/report) could not run. Here, not in tests/report's
    conftest: under pytest-xdist the controller, which writes the summary, collects nothing."""
    reason = missing()
    if reason and not os.environ.get("ACTGEN_REQUIRE_CHROMIUM"):
        terminalreporter.write_line(f"browser tests (tests/report/test_report_browser.py) not run: {reason}")
