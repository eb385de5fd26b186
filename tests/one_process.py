"""Many ``actgen`` command lines in ONE child process (a uniquely named module: tests/ is on
``sys.path`` through the root conftest): forked from the test process (tests/forked_cli.py: the
interpreter and actgen's imports are not paid again), a fresh interpreter when a fork is unsafe.

Why: a fresh ``python -m actgen`` pays the interpreter, the imports (numpy, matplotlib,
OpenCascade, pybullet) and the library load again for every command line; tests that only need
each command's exit code, output and files (not the process itself) run their commands here, one
after another, in a child process of their own (so OpenCascade and pybullet stay out of pytest's
process). Each command's standard output and error are captured on their own; its exit code is
``main``'s return value (or argparse's ``SystemExit``).

Run as a script: ``python one_process.py COMMANDS.json RESULTS.json``; COMMANDS.json holds
``[{"argv": [...], "cwd": "..."}, ...]``, RESULTS.json gets one ``{"returncode", "stdout",
"stderr"}`` per command. ``run_here`` runs one command line in the calling process instead.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

import forked_cli


@dataclass
class Ran:
    """One command line's outcome, shaped like ``subprocess.CompletedProcess`` for the asserts."""

    returncode: int
    stdout: str
    stderr: str


def run_in_one_process(
    commands: list[tuple[list[str], Path]], tmp: Path, timeout: float = 900, umask: int | None = None
) -> list[Ran]:
    """Run ``(argv, cwd)`` pairs in order in one child interpreter; one ``Ran`` per pair."""
    tmp.mkdir(parents=True, exist_ok=True)
    given, results = tmp / "commands.json", tmp / "results.json"
    given.write_text(json.dumps([{"argv": [str(a) for a in argv], "cwd": str(cwd)} for argv, cwd in commands]))
    argv = [__file__, str(given), str(results)]
    code = f"import runpy, sys\nsys.argv = {argv!r}\nrunpy.run_path(sys.argv[0], run_name='__main__')\n"
    done = forked_cli.run_script(code, cwd=Path(__file__).parent, timeout=timeout, umask=-1 if umask is None else umask)
    if done.returncode != 0 or not results.exists():
        raise AssertionError(f"the command runner died (exit {done.returncode}):\n{done.stderr[-3000:]}")
    return [Ran(**r) for r in json.loads(results.read_text())]


def run_here(*argv: object, cwd: Path | None = None) -> Ran:
    """``actgen ARGV`` in THIS process (its ``main``), from ``cwd``: for tests of what a command
    answers (exit code, messages, files), not of the process; nothing imported that pytest's
    process should not hold (no OpenCascade or pybullet world)."""
    before = os.getcwd()
    try:
        return Ran(**_one([str(a) for a in argv], str(cwd or before)))
    finally:
        os.chdir(before)


def _one(argv: list[str], cwd: str) -> dict:
    from actgen.cli import main

    out, err = io.StringIO(), io.StringIO()
    os.chdir(cwd)
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse refusing an argument
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException:  # noqa: BLE001 - reported as the command's own failure, as a process would
            traceback.print_exc()
            code = 1
    return {"returncode": code, "stdout": out.getvalue(), "stderr": err.getvalue()}


if __name__ == "__main__":
    commands = json.loads(Path(sys.argv[1]).read_text())
    ran = [_one(c["argv"], c["cwd"]) for c in commands]
    Path(sys.argv[2]).write_text(json.dumps(ran))
