"""Paths and the scenario runner of the pybullet cell tests (a uniquely named module: in
rootdir mode every folder's ``conftest`` is the same module name). Every pybullet scenario runs
in its own process (``run_isolated``: a fork of the test process, ``forked_cli``), so a crash in
the C library fails one test only."""

from __future__ import annotations

import json
import textwrap
import time
from dataclasses import dataclass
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


# The demo recipe's recorded runs in text mode, one per route, shared by the tests that read them
# (the skill-line streaming test, the demo placement and determinism tests, the generated
# controller's report): the route's options, with the seed the readers need.
STREAMED_ROUTES = {
    "in-process": ["--seed", "5"],
    "controller": ["--via-controller", "--seed", "7"],
    "krl": ["--controller", "krl"],
}


@dataclass
class Streamed:
    """One ``actgen run RECIPE --record DIR`` as it streamed: stdout lines with their arrival
    times and, for each, whether the run's ``summary.json`` was written yet (the record is written
    when the cell closes, after the last skill), the exit code, stderr, the record folder and its
    ``summary.json`` (the run report)."""

    lines: list[str]
    arrived: list[float]
    summary_written: list[bool]
    returncode: int
    stderr: str
    record: Path

    @property
    def summary(self) -> dict:
        return json.loads((self.record / "summary.json").read_text())


def stream_run(route: str, record: Path) -> Streamed:
    """The demo recipe on ``route`` (``STREAMED_ROUTES``), recorded into ``record``."""
    recipe = MODELS / "recipes" / "assembly.json"
    command = ["run", recipe, "--cell", CELL, *STREAMED_ROUTES[route], "--record", record]
    process = forked_cli.popen(command, cwd=ROOT)
    lines, arrived, written = [], [], []
    try:
        for line in process.stdout:
            lines.append(line)
            arrived.append(time.monotonic())
            written.append((record / "summary.json").exists())
        process.wait(timeout=180)
    finally:
        process.kill()
        err = process.stderr_text()
        process.close()
    return Streamed(lines, arrived, written, process.returncode, err, record)
