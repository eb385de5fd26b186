"""Fixtures every test folder may use: the shipped model library, loaded once per session."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

import background
import forked_cli
from actgen.library import Library

SHIPPED_MODELS = Path(__file__).resolve().parents[1] / "activity_models"

# Hypothesis's defaults time each example (a 200 ms deadline) and how fast inputs are drawn (the
# too_slow health check): timed assertions, which fail on a loaded machine (a cad round-trip test
# did while the background lane ran beside it) and prove nothing about the property. A test that
# passes its own settings keeps them; what it leaves out comes from here.
settings.register_profile("actgen", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("actgen")

# Started in the background by a shell without job control (``make test &`` in a script, nohup),
# the suite begins with SIGINT ignored and every command it starts inherits that, so the Ctrl-C
# tests (exit 130) met runs that could not be interrupted and ran to their end. With Python's own
# handler here, the commands start with the default disposition, as from a terminal.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session", autouse=True)
def _the_test_runs_own_environment(tmp_path_factory):
    """actgen's cache of loaded files goes to the test run's own folder, never the user's home, and
    ACTGEN_ROBOT_TOKEN / ACTGEN_CELL_TOKEN in a developer's shell would change generated code.
    Session-wide (not per test): module- and session-scoped fixtures start commands before any
    function-scoped fixture runs, and those commands must not read or fill the user's cache either."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ACTGEN_CACHE_DIR", str(tmp_path_factory.mktemp("actgen-cache")))
        patch.delenv("ACTGEN_CACHE", raising=False)
        patch.delenv("ACTGEN_ROBOT_TOKEN", raising=False)
        patch.delenv("ACTGEN_CELL_TOKEN", raising=False)
        yield


@pytest.fixture(scope="session")
def shipped_library() -> Library:
    """The shipped library, checked clean (tests must not change it: models are immutable)."""
    library = Library.load(SHIPPED_MODELS)
    library.raise_for_errors()
    return library


def recorded_assembly_command(folder: Path) -> list[str]:
    """The demo recipe in the pybullet cell with ``--record FOLDER/rec --json --html FOLDER/run.html``
    (tests/docs recognises docs/cell.md's recorded run in it)."""
    return [
        "run",
        str(SHIPPED_MODELS / "recipes" / "assembly.json"),
        "--cell",
        str(SHIPPED_MODELS / "cells" / "iiwa_cell.yaml"),
        "--record",
        str(folder / "rec"),
        "--json",
        "--html",
        str(folder / "run.html"),
    ]


@background.job("recorded_assembly_run")
def _recorded_assembly_run(folder: Path) -> tuple[Path, subprocess.CompletedProcess]:
    return folder, forked_cli.run(
        recorded_assembly_command(folder), cwd=SHIPPED_MODELS.parent, timeout=600, umask=0o022
    )


@pytest.fixture(scope="session")
def recorded_assembly_run(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """The demo recipe in the pybullet cell, recorded, once per session in a process of its own
    (pybullet, and the umask 022 of a user's shell; forked from this one, tests/forked_cli.py; in
    the background lane, tests/background.py): the run report's browser test reads its report,
    the umask test its files, the docs test its exit code."""
    return background.result("recorded_assembly_run", tmp_path_factory)


@pytest.fixture(scope="session", autouse=True)
def _background_lane(request, tmp_path_factory, _the_test_runs_own_environment):
    """The long runs the collected tests read, started now in one background child (tests/background.py)."""
    background.start(request.session.items, tmp_path_factory)
    yield
    background.stop()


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
    conftest: the root conftest's summary is written once per run, whichever tests were collected."""
    reason = missing()
    if reason and not os.environ.get("ACTGEN_REQUIRE_CHROMIUM"):
        terminalreporter.write_line(f"browser tests (tests/report/test_report_browser.py) not run: {reason}")
