"""Fixtures for the pybullet cell tests (helpers live in ``sim_helpers``).

``ROOT``, ``CELL`` and ``MODELS`` are re-exported because in rootdir mode every folder's
conftest is the one module ``conftest``, and other folders' tests import those names from it."""

from __future__ import annotations

import pytest
from sim_helpers import CELL, MODELS, ROOT, Streamed, run_isolated, stream_run

# The recorder's Gantt chart (matplotlib's figure, lines, patches): imported here once, so the
# forked ``--record`` runs of these tests (eight) inherit it instead of importing it each (~0.2 s).
import actgen.diagrams.gantt  # noqa: F401

__all__ = ["CELL", "MODELS", "ROOT"]


@pytest.fixture
def isolated():
    return run_isolated


@pytest.fixture(scope="session")
def streamed(tmp_path_factory):
    """``streamed(route)``: the demo recipe's recorded run on that route (``STREAMED_ROUTES``),
    run once in the session for every test that reads it."""
    done: dict[str, Streamed] = {}

    def run(route: str) -> Streamed:
        if route not in done:
            done[route] = stream_run(route, tmp_path_factory.mktemp(f"streamed-{route}") / "rec")
        return done[route]

    return run
