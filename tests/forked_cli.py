"""actgen commands in a forked child of the test process, for tests about what a command does
rather than about its entry point (one test per command family still runs ``python -m actgen``).

The child is a process of its own, as with ``python -m actgen``: its own exit code, stdout and
stderr on its own file descriptors (so the cell processes it starts write there too), its own
``actgen.cli.main`` globals, and a crash in pybullet or OpenCascade fails that one test only. What
it does not pay again is the interpreter's start and actgen's imports (about 1 s CPU a command on
the reference machine; a pybullet demo run costs 1.5 s more): they are made once, in this process,
before the first fork. With another thread running here a fork could inherit a held lock, so then
the command runs as ``python -m actgen`` instead (same result, only slower).
"""

from __future__ import annotations

import faulthandler
import importlib
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import IO

ROOT = Path(__file__).resolve().parents[1]
# What the commands the tests run import lazily (the run routes, pybullet, the recorder's PNG writer).
PRELOAD = (
    "actgen.cli",
    "actgen.cli.run",
    "actgen.cli.recipe",
    "actgen.runtime.backends.pybullet",
    "actgen.runtime.backends.controller",
    "actgen.sim.scene",
    "actgen.sim.record",
    "pybullet",
    "matplotlib.image",
    "numpy.random",
)
_loaded = False


def _preload() -> None:
    global _loaded
    if not _loaded:
        for name in PRELOAD:
            importlib.import_module(name)
        _loaded = True


class Forked:
    """A running command: ``stdout`` streams (a pipe), ``stderr`` is read when it has ended."""

    def __init__(
        self,
        args: list[str],
        target: Callable[[], int],
        cwd: Path,
        env: Mapping[str, str] | None,
        stdin: str | None,
    ):
        _preload()
        self.args = args
        self.returncode: int | None = None
        self._err = tempfile.TemporaryFile()
        self._in = tempfile.TemporaryFile()
        self._in.write((stdin or "").encode())
        self._in.seek(0)
        out_r, out_w = os.pipe()
        self._done_r, done_w = os.pipe()  # closed (EOF here) when the child exits
        self.pid = os.fork()
        if self.pid == 0:  # pragma: no cover - the child
            os.close(out_r)
            os.close(self._done_r)
            _child(target, self.args, cwd, env, (self._in.fileno(), out_w, self._err.fileno()))
        os.close(out_w)
        os.close(done_w)
        self.stdout: IO[str] = os.fdopen(out_r, "r", encoding="utf-8")

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the exit (``subprocess.TimeoutExpired`` after ``timeout`` s, the child still running)."""
        if self.returncode is None:
            readable, _, _ = select.select([self._done_r], [], [], timeout)
            if not readable:
                raise subprocess.TimeoutExpired(self.args, timeout or 0.0)
            _, status = os.waitpid(self.pid, 0)
            os.close(self._done_r)
            self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def read_all(self, deadline: float) -> str:
        """All of stdout: until every process holding the pipe closed it (or ``deadline``)."""
        chunks, fd = [], self.stdout.fileno()
        while True:
            readable, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not readable:
                raise subprocess.TimeoutExpired(self.args, 0.0)
            chunk = os.read(fd, 65536)
            if not chunk:
                return b"".join(chunks).decode("utf-8", errors="replace")
            chunks.append(chunk)

    def poll(self) -> int | None:
        try:
            return self.wait(0.0)
        except subprocess.TimeoutExpired:
            return None

    def kill(self) -> None:
        """Kill a child still running, and reap it."""
        if self.returncode is None:
            os.kill(self.pid, signal.SIGKILL)
            self.wait()

    def stderr_text(self) -> str:
        self._err.seek(0)
        return self._err.read().decode("utf-8", errors="replace")

    def close(self) -> None:
        self.stdout.close()
        self._err.close()
        self._in.close()


def _child(
    target: Callable[[], int], args: list[str], cwd: Path, env: Mapping[str, str] | None, fds: tuple[int, int, int]
) -> None:
    """Become the command: cwd, environment, fds 0-2, then ``target``; never returns."""
    code = 1
    try:
        os.chdir(cwd)
        if env is not None:
            os.environ.clear()
            os.environ.update(env)
        for fd, number in zip(fds, (0, 1, 2)):
            os.dup2(fd, number)
        sys.stdin = open(0, encoding="utf-8", closefd=False)
        sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
        sys.stderr = open(2, "w", encoding="utf-8", closefd=False)
        if faulthandler.is_enabled():  # pytest's writes to the terminal: a crash here belongs to our stderr
            faulthandler.enable(file=sys.stderr)
        sys.argv = list(args)
        code = target()
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        traceback.print_exc()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:
                pass
        os._exit(code)


def _actgen(argv: Sequence[object]) -> tuple[list[str], Callable[[], int]]:
    args = ["actgen", *map(str, argv)]

    def target() -> int:
        from actgen.cli import main

        return main(args[1:])

    return args, target


def _script(code: str) -> tuple[list[str], Callable[[], int]]:
    def target() -> int:
        exec(compile(code, "<scenario>", "exec"), {"__name__": "__main__"})
        return 0

    return ["python", "-c", code], target


def _module(name: str, argv: Sequence[object]) -> tuple[list[str], Callable[[], int]]:
    args = [name, *map(str, argv)]  # sys.argv as ``python -m NAME ARGV`` sets it (argv[0] the module's)

    def target() -> int:
        return importlib.import_module(name).main(args[1:])

    return args, target


def popen_module(name: str, argv: Sequence[object], cwd: Path = ROOT, env: Mapping[str, str] | None = None) -> Forked:
    """``python -m NAME ARGV`` (a module with ``main(argv) -> int``, as actgen's process entry
    points are) started in a forked child: a cell or virtual controller process a test starts
    beside the command it tests, without a fresh interpreter's imports."""
    if not single_threaded():
        raise RuntimeError(f"popen needs a single-threaded test process; threads left running: {_other_threads()}")
    return Forked(*_module(name, argv), cwd, env, None)


def popen(argv: Sequence[object], cwd: Path = ROOT, env: Mapping[str, str] | None = None) -> Forked:
    """``actgen ARGV`` started in a forked child (see the module docstring)."""
    if not single_threaded():
        raise RuntimeError(f"popen needs a single-threaded test process; threads left running: {_other_threads()}")
    return Forked(*_actgen(argv), cwd, env, None)


def run(
    argv: Sequence[object],
    cwd: Path = ROOT,
    env: Mapping[str, str] | None = None,
    timeout: float = 120.0,
    input: str | None = None,
    umask: int = -1,
) -> subprocess.CompletedProcess:
    """``actgen ARGV`` to its end, like ``subprocess.run([python, -m, actgen, ...], capture_output=True,
    text=True)``: in a forked child when this process is single-threaded, else in a new interpreter;
    ``umask`` as in ``subprocess.run`` (-1: this process's)."""
    fallback = [sys.executable, "-m", "actgen", *map(str, argv)]
    return _complete(_actgen(argv), fallback, cwd, env, timeout, input, umask)


def run_script(
    code: str, cwd: Path = ROOT, timeout: float = 120.0, input: str | None = None, umask: int = -1
) -> subprocess.CompletedProcess:
    """Python ``code`` to its end, like ``subprocess.run([python, -c, code], ...)`` (see ``run``);
    ``umask`` as in ``subprocess.run`` (-1: this process's)."""
    return _complete(_script(code), [sys.executable, "-c", code], cwd, None, timeout, input, umask)


def single_threaded(wait: float = 0.5) -> bool:
    """Whether only the main thread runs, after giving threads that are ending (a test's helper
    thread finishing its last reply) up to ``wait`` seconds."""
    deadline = time.monotonic() + wait
    for thread in threading.enumerate():
        if thread is not threading.main_thread():
            thread.join(max(0.0, deadline - time.monotonic()))
    return threading.active_count() == 1


def _other_threads() -> str:
    return ", ".join(t.name for t in threading.enumerate() if t is not threading.main_thread())


def _complete(
    command: tuple[list[str], Callable[[], int]],
    fallback: list[str],
    cwd: Path,
    env: Mapping[str, str] | None,
    timeout: float,
    input: str | None,
    umask: int = -1,
) -> subprocess.CompletedProcess:
    if not single_threaded():  # a test of its own thread, or a fixture that left one (it costs speed: say so)
        warnings.warn(
            f"forked_cli ran {fallback[2:4]} as a new interpreter: threads running: {_other_threads()}", stacklevel=3
        )
        return subprocess.run(
            fallback, capture_output=True, text=True, timeout=timeout, cwd=cwd, env=env, input=input, umask=umask
        )
    before = os.umask(umask) if umask >= 0 else None  # the child inherits it; this process keeps its own
    try:
        child = Forked(*command, cwd, env, input)
    finally:
        if before is not None:
            os.umask(before)
    deadline = time.monotonic() + timeout
    try:
        out = child.read_all(deadline)
        code = child.wait(max(0.0, deadline - time.monotonic()))
        # args: the command line the fallback runs (python -m actgen ...), whichever way it ran
        return subprocess.CompletedProcess(fallback, code, out, child.stderr_text())
    finally:
        child.kill()
        child.close()
