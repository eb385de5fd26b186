"""Helpers of the CAD tests (a module of its own: ``from conftest import`` would pick up another
folder's conftest when the whole suite runs). OpenCascade runs only in child processes, never in
pytest's: a batch of CLI commands (``actgen.cli.main`` per command, output captured) or of scenario
scripts runs in one child process (forked from pytest's, tests/forked_cli.py), so a crash in the
C++ library fails the tests of that batch, never the session, and the ~1 s start of OCP is paid
once per batch instead of once per command."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import forked_cli

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
CAD = MODELS / "cad"
SESSION = CAD / "assembly.session.yaml"
TASK = MODELS / "tasks" / "assembly.yaml"
CELL = MODELS / "cells" / "iiwa_cell.yaml"

_RUNNER = r"""
import contextlib, io, json, runpy, sys, traceback
import numpy as np
jobs = json.loads(sys.stdin.read())
results = []
for job in jobs:
    out, err = io.StringIO(), io.StringIO()
    box = {}
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            if job["kind"] == "cli":
                from actgen.cli import main
                code = main(job["argv"])
            elif job["kind"] == "script":
                sys.argv = [job["path"], *job["argv"]]
                runpy.run_path(job["path"], run_name="__main__")
                code = 0
            else:
                exec(compile(job["code"], job["name"], "exec"),
                     {"emit": lambda value: box.update(value=value), "np": np})
                code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    except Exception:
        code, box["error"] = 99, traceback.format_exc()
    results.append({"code": code, "stdout": out.getvalue(), "stderr": err.getvalue(), **box})
print("RESULTS " + json.dumps(results))
"""


@dataclass
class Done:
    """What one batched job gave: exit code, captured output, and a scenario's emitted value."""

    returncode: int
    stdout: str
    stderr: str
    value: Any = None
    error: str = ""

    def json(self) -> dict:
        assert self.returncode == 0, self.stderr or self.error
        return json.loads(self.stdout)

    def result(self) -> Any:
        assert self.returncode == 0 and not self.error, self.error or self.stderr
        return self.value


def cli(*argv: object) -> dict:
    return {"kind": "cli", "argv": [str(a) for a in argv]}


def script(path: Path, *argv: object) -> dict:
    return {"kind": "script", "path": str(path), "argv": [str(a) for a in argv]}


def code(name: str, text: str) -> dict:
    return {"kind": "code", "name": name, "code": textwrap.dedent(text)}


def batch(jobs: Sequence[dict], timeout: float = 300.0) -> list[Done]:
    """Run ``jobs`` in order in one child process (cwd: the project root): a forked child of the
    test process (tests/forked_cli.py: the interpreter and actgen's imports are not paid again;
    OpenCascade is imported in the child only), a fresh interpreter when the fork is unsafe."""
    done = forked_cli.run_script(_RUNNER, cwd=ROOT, timeout=timeout, input=json.dumps(list(jobs)))
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULTS ")]
    if done.returncode != 0 or not lines:
        raise AssertionError(
            f"the batch process died (exit {done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}"
        )
    return [
        Done(r["code"], r["stdout"], r["stderr"], r.get("value"), r.get("error", "")) for r in json.loads(lines[-1][8:])
    ]


def run_actgen(*argv: object, timeout: float = 120.0, fresh: bool = False) -> subprocess.CompletedProcess:
    """One actgen command in a process of its own: forked from the test process (tests/forked_cli.py),
    or with ``fresh`` as a user runs it, ``python -m actgen`` (the CAD family's one such test)."""
    if not fresh:
        return forked_cli.run(argv, cwd=ROOT, timeout=timeout)
    return subprocess.run(
        [sys.executable, "-m", "actgen", *map(str, argv)], capture_output=True, text=True, timeout=timeout, cwd=ROOT
    )
