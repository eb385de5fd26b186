"""Fixtures for the robot-code tests (helpers live in ``robotcode_helpers``: a unique module name)."""

from __future__ import annotations

import json

import pytest
from robotcode_helpers import MODELS, PcServer

import background
import forked_cli

# Each vendor's cell with its own language's program in the interpreter as the robot controller
# (the configuration tests' runs; the vendor-cell test reads the same runs for its placements).
VENDOR_RUNS = {
    "kr6_cell.yaml": ["--controller", "krl", "--seed", "8"],
    "irb1200_cell.yaml": ["--controller", "rapid"],
}


@pytest.fixture
def pc():
    """The PC side on loopback, closed after the test."""
    server = PcServer()
    yield server
    server.close()


@background.job("vendor_runs")
def _vendor_runs(_folder) -> dict[str, tuple[int, dict, str]]:
    """``actgen run`` of the assembly on each vendor cell through its language's program: (exit
    code, report, stderr) by cell (a pybullet run each), in the background lane (tests/background.py)."""
    done = {}
    for cell, options in VENDOR_RUNS.items():
        recipe, path = MODELS / "recipes" / "assembly.json", MODELS / "cells" / cell
        command = ["run", str(recipe), "--cell", str(path), *options, "--json"]
        result = forked_cli.run(command, cwd=MODELS.parent, timeout=600)
        done[cell] = (result.returncode, json.loads(result.stdout or "{}"), result.stderr)
    return done


@pytest.fixture(scope="session")
def vendor_runs(tmp_path_factory) -> dict[str, tuple[int, dict, str]]:
    return background.result("vendor_runs", tmp_path_factory)


@pytest.fixture(scope="session")
def vendor_run(vendor_runs):
    """``vendor_run(cell)``: the assembly's run on that vendor cell, once in the session for every
    test that reads it."""
    return vendor_runs.__getitem__
