"""Fixtures for the pybullet cell tests (helpers live in ``sim_helpers``).

``ROOT``, ``CELL`` and ``MODELS`` are re-exported because in rootdir mode every folder's
conftest is the one module ``conftest``, and other folders' tests import those names from it."""

from __future__ import annotations

import pytest
from sim_helpers import CELL, MODELS, ROOT, run_isolated

# The recorder's Gantt chart (matplotlib's figure, lines, patches): imported here once, so the
# forked ``--record`` runs of these tests (eight) inherit it instead of importing it each (~0.2 s).
import actgen.diagrams.gantt  # noqa: F401

__all__ = ["CELL", "MODELS", "ROOT"]


@pytest.fixture
def isolated():
    return run_isolated
