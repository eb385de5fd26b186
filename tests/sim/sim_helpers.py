"""Paths and the scenario runner of the pybullet cell tests (a uniquely named module: in
rootdir mode every folder's ``conftest`` is the same module name). Every pybullet scenario runs
in its own process (``run_isolated``: a fork of the test process, ``forked_cli``), so a crash in
the C library fails one test only."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import forked_cli

ROOT = Path(__file__).resolve().parents[2]
CELL = ROOT / "activity_models" / "cells" / "iiwa_cell.yaml"
MODELS = ROOT / "activity_models"

PRELUDE = f"""
import json, math, sys
import numpy as np
CELL = {str(CELL)!r}
MODELS = {str(MODELS)!r}
def emit(value):
    print("RESULT " + json.dumps(value))
"""


def run_isolated(code: str, timeout: float = 120.0) -> object:
    """Run ``code`` in a process of its own; it reports through ``emit(value)``; return that value."""
    script = PRELUDE + textwrap.dedent(code)
    done = forked_cli.run_script(script, cwd=ROOT, timeout=timeout)
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULT ")]
    if done.returncode != 0 or not lines:
        raise AssertionError(
            f"scenario process failed (exit {done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}"
        )
    return json.loads(lines[-1][len("RESULT ") :])
