"""Fixtures for the pybullet cell tests (helpers live in ``sim_helpers``).

``ROOT``, ``CELL`` and ``MODELS`` are re-exported because in rootdir mode every folder's
conftest is the one module ``conftest``, and other folders' tests import those names from it."""

from __future__ import annotations

import pytest
from sim_helpers import CELL, MODELS, ROOT, STREAMED_ROUTES, Streamed, run_isolated, stream_run

# The recorder's Gantt chart (matplotlib's figure, lines, patches): imported here once, so the
# forked ``--record`` runs of these tests (eight) inherit it instead of importing it each (~0.2 s).
import actgen.diagrams.gantt  # noqa: F401
import background

__all__ = ["CELL", "MODELS", "ROOT"]


@pytest.fixture
def isolated():
    return run_isolated


@background.job("streamed_runs")
def _streamed_runs(folder) -> dict[str, Streamed]:
    """The demo recipe's recorded run on every route (``STREAMED_ROUTES``), in the background lane
    (tests/background.py): each streams through its pipe to the lane, as it did to the test process."""
    runs = {}
    for route in STREAMED_ROUTES:
        (folder / route).mkdir()
        runs[route] = stream_run(route, folder / route / "rec")
    return runs


@pytest.fixture(scope="session")
def streamed_runs(tmp_path_factory) -> dict[str, Streamed]:
    return background.result("streamed_runs", tmp_path_factory)


@pytest.fixture(scope="session")
def streamed(streamed_runs):
    """``streamed(route)``: the demo recipe's recorded run on that route (``STREAMED_ROUTES``),
    run once in the session for every test that reads it."""
    return streamed_runs.__getitem__
