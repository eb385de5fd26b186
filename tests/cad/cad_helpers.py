"""Helpers of the CAD tests (a module of its own: ``from conftest import`` would pick up another
folder's conftest when the whole suite runs). OpenCascade runs only in child processes, never in
pytest's: a batch of CLI commands (``actgen.cli.main`` per command, output captured) or of scenario
scripts runs in one child process, so a crash in the C++ library fails the tests of that batch,
never the session. Each batch is a fork of one process per test session that has imported
OpenCascade (``_Zygote``): OCP's start (about 1.3 s of CPU) is paid once per session instead of
once per batch, and every batch still starts from that same state, whatever the one before did."""

from __future__ import annotations

import atexit
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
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
    """Run ``jobs`` in order in one child process (cwd: the project root, this process's
    environment): a fork of the session's OpenCascade process (``_Zygote``)."""
    done = _zygote().run(_RUNNER, json.dumps(list(jobs)), timeout)
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULTS ")]
    if done.returncode != 0 or not lines:
        raise AssertionError(
            f"the batch process died (exit {done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}"
        )
    return [
        Done(r["code"], r["stdout"], r["stderr"], r.get("value"), r.get("error", "")) for r in json.loads(lines[-1][8:])
    ]


# The session's OpenCascade process: imports what the batches use, then forks one child per
# request line; the child takes the request's environment, cwd and files as fds 0-2 and runs the
# batch runner. Replies: "PID n" when the child runs, "DONE code" when it has ended.
_ZYGOTE = r"""
import faulthandler, json, os, sys, traceback
import numpy
import actgen.cli, actgen.cad.assembly, actgen.cad.geometry
from actgen.cad import occt
occt.ocp()
print("READY", flush=True)
for line in sys.stdin:
    request = json.loads(line)
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            os.chdir(request["cwd"])
            os.environ.clear()
            os.environ.update(request["env"])
            for name, fd in (("input", 0), ("out", 1), ("err", 2)):
                os.dup2(os.open(request[name], os.O_RDONLY if fd == 0 else os.O_WRONLY), fd)
            sys.stdin = open(0, encoding="utf-8", closefd=False)
            sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
            sys.stderr = open(2, "w", encoding="utf-8", closefd=False)
            faulthandler.enable(file=sys.stderr)
            exec(compile(request["code"], "<batch>", "exec"), {"__name__": "__main__"})
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        except BaseException:
            traceback.print_exc()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    print("PID", pid, flush=True)
    _, status = os.waitpid(pid, 0)
    print("DONE", os.waitstatus_to_exitcode(status), flush=True)
"""


class _Zygote:
    """The session's process with OpenCascade imported (started on first use, ended at exit)."""

    def __init__(self) -> None:
        self.log = tempfile.TemporaryFile()
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
        self.process = subprocess.Popen(
            [sys.executable, "-c", _ZYGOTE], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, env=env
        )
        self._expect("READY", 300.0)

    def alive(self) -> bool:
        return self.process.poll() is None

    def _expect(self, word: str, timeout: float) -> str:
        """The next reply line, which must start with ``word``; TimeoutExpired after ``timeout`` s."""
        stdout = self.process.stdout
        assert stdout is not None
        readable, _, _ = select.select([stdout], [], [], timeout)
        if not readable:
            raise subprocess.TimeoutExpired(["cad zygote", word], timeout)
        line = stdout.readline().decode()
        if not line.startswith(word):
            self.log.seek(0)
            raise AssertionError(
                f"the CAD batch process died (wanted {word}, got {line!r}):\n{self.log.read()[-4000:]}"
            )
        return line[len(word) :].strip()

    def run(self, code: str, stdin: str, timeout: float) -> subprocess.CompletedProcess:
        """``code`` with ``stdin`` in a fork of this process, to its end (killed after ``timeout`` s)."""
        with tempfile.TemporaryDirectory() as folder:
            files = {name: os.path.join(folder, name) for name in ("input", "out", "err")}
            for name, text in (("input", stdin), ("out", ""), ("err", "")):
                with open(files[name], "w", encoding="utf-8") as handle:
                    handle.write(text)
            request = {"code": code, "cwd": str(ROOT), "env": dict(os.environ), **files}
            assert self.process.stdin is not None
            self.process.stdin.write((json.dumps(request) + "\n").encode())
            self.process.stdin.flush()
            pid = int(self._expect("PID", 60.0))
            try:
                returncode = int(self._expect("DONE", timeout))
            except subprocess.TimeoutExpired:
                os.kill(pid, signal.SIGKILL)
                self._expect("DONE", 60.0)
                raise
            out, err = (Path(files[name]).read_text(encoding="utf-8", errors="replace") for name in ("out", "err"))
        return subprocess.CompletedProcess(["cad batch"], returncode, out, err)

    def close(self) -> None:
        if self.alive():
            assert self.process.stdin is not None
            self.process.stdin.close()
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


_started: list[_Zygote] = []


def _zygote() -> _Zygote:
    if not _started or not _started[0].alive():
        _started[:] = [_Zygote()]
        atexit.register(_started[0].close)
    return _started[0]


def run_actgen(*argv: object, timeout: float = 120.0, fresh: bool = False) -> subprocess.CompletedProcess:
    """One actgen command in a process of its own: forked from the test process (tests/forked_cli.py),
    or with ``fresh`` as a user runs it, ``python -m actgen`` (the CAD family's one such test: ``cad parts``)."""
    if not fresh:
        return forked_cli.run(argv, cwd=ROOT, timeout=timeout)
    return subprocess.run(
        [sys.executable, "-m", "actgen", *map(str, argv)], capture_output=True, text=True, timeout=timeout, cwd=ROOT
    )
