"""Fixtures for the robot-code tests (helpers live in ``robotcode_helpers``: a unique module name)."""

from __future__ import annotations

import json

import pytest
from robotcode_helpers import MODELS, PcServer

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


@pytest.fixture(scope="session")
def vendor_run():
    """``actgen run`` of the assembly on a vendor cell through its language's program: (exit code,
    report, stderr), run once per cell in the session (a pybullet run each)."""
    done: dict[str, tuple[int, dict, str]] = {}

    def run(cell: str) -> tuple[int, dict, str]:
        if cell not in done:
            recipe, path = MODELS / "recipes" / "assembly.json", MODELS / "cells" / cell
            command = ["run", str(recipe), "--cell", str(path), *VENDOR_RUNS[cell], "--json"]
            result = forked_cli.run(command, cwd=MODELS.parent, timeout=600)
            done[cell] = (result.returncode, json.loads(result.stdout or "{}"), result.stderr)
        return done[cell]

    return run
