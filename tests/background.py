"""The suite's few long runs that tests only read (a recorded pybullet run, the docs' commands, the
quick demo, the two-robot runs, ...), started in ONE background child of the test process when
the session starts, one after another in the order their first readers come (a uniquely named
module: tests/ is on ``sys.path`` through the root conftest).

Why: ``make test`` is one pytest process, so on CI's two cores one core waited while, say, the
docs' thirty commands ran before their tests. Here the "lane" (a fork of the test process,
``forked_cli.Forked``: no new interpreter, no second collection) runs them beside the tests that
come first, and a reader waits only for what is not finished yet. Each job runs exactly as its
fixture ran it before (the same commands, processes and umask); only when it starts changes.

A job is registered with ``@job(NAME)``, NAME being the fixture its readers request (directly or
through another fixture); the fixture returns ``result(NAME, tmp_path_factory)``. Nothing is
started for jobs no collected test reads (``pytest tests/sim`` starts only tests/sim's), and
with another thread running in the test process (a fork could inherit a held lock) every job runs
in its fixture, as before. The lane has its own actgen cache folder, so no test sees the cache
entries it writes (nor a half-written one) while it runs. A job's failure is its readers' error.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import select
import signal
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import forked_cli

JOBS: dict[str, Callable[[Path], Any]] = {}
RESULT = "result.pickle"
WAIT = 540.0  # seconds a reader waits for its job at most (within CI's budget): "does not hang", never a timing


def job(name: str) -> Callable[[Callable[[Path], Any]], Callable[[Path], Any]]:
    """Register ``function(folder) -> picklable result`` as the job behind fixture ``name``."""

    def register(function: Callable[[Path], Any]) -> Callable[[Path], Any]:
        known = JOBS.get(name)  # the same module imported twice (tests/report imports tests.conftest) is one job
        where = (function.__code__.co_filename, function.__qualname__)
        assert known is None or (known.__code__.co_filename, known.__qualname__) == where, f"two jobs named {name}"
        JOBS.setdefault(name, function)
        return function

    return register


class _Lane:
    """The background child, the jobs it runs in order, and what it has reported finished."""

    def __init__(self, order: list[str], folders: dict[str, Path], cache: Path):
        self.order, self.folders, self.finished, self._heard = order, folders, set(), b""
        parent = os.getpid()

        def target() -> int:
            os.setsid()  # a group of its own: stop() ends it with whatever its jobs started
            _end_with_the_test_process(parent)
            os.environ["ACTGEN_CACHE_DIR"] = str(cache)
            report = os.dup(1)  # the readers' pipe: only job names; whatever the jobs print goes to stderr
            os.dup2(2, 1)
            for name in order:
                if os.getppid() != parent:  # the test process died during a job that caught the signal
                    os.killpg(0, signal.SIGKILL)
                _run_job(name, folders[name])
                _done_here[name] = folders[name]
                os.write(report, f"{name}\n".encode())  # its result is written whole (renamed) by now
            return 0

        self.child = forked_cli.Forked(["background-lane", *order], target, forked_cli.ROOT, None, None)

    def wait_for(self, name: str) -> None:
        """Until the lane has reported ``name``. A lane that ended without reaching it fails the
        reader at once (its exit is seen by ``waitpid``, not only by the pipe, which a process the
        lane forked may still hold open); a job hanging past ``WAIT`` seconds fails it too."""
        fd, deadline = self.child.stdout.fileno(), time.monotonic() + WAIT
        while name not in self.finished:
            readable, _, _ = select.select([fd], [], [], min(1.0, max(0.0, deadline - time.monotonic())))
            chunk = os.read(fd, 4096) if readable else None
            if chunk:
                *lines, self._heard = (self._heard + chunk).split(b"\n")
                self.finished.update(line.decode() for line in lines)
                continue
            if chunk == b"":  # every holder closed the pipe: the lane itself has exited
                self._reap(0)
            elif self._reap(os.WNOHANG) is None and time.monotonic() < deadline:
                continue  # nothing yet, the lane still running
            how = "hangs" if self.child.returncode is None else f"ended (exit {self.child.returncode})"
            self.stop()
            raise AssertionError(f"the background lane {how} before {name}:\n{self.child.stderr_text()[-5000:]}")

    def _reap(self, options: int) -> int | None:
        """The lane's exit code once it has exited (reaped here, ``options`` as ``waitpid``'s),
        else None."""
        if self.child.returncode is None:
            pid, status = os.waitpid(self.child.pid, options)
            if pid == 0:
                return None
            self.child.returncode = os.waitstatus_to_exitcode(status)
            os.close(self.child._done_r)  # noqa: SLF001 - Forked.wait's own step, as it would after its waitpid
        return self.child.returncode

    def stop(self) -> None:
        """End the lane and everything it started (its process group, which outlives a lane that
        ended first), and reap it."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.child.pid, signal.SIGKILL)
        self._reap(0)


def _end_with_the_test_process(parent: int) -> None:
    """In the lane: when the test process dies (killed by CI's timeout, say), end the lane's whole
    group at once, instead of its jobs running on and starting commands for minutes (Linux's
    parent-death signal; elsewhere the lane ends at its next report, on the closed pipe)."""
    lane = os.getpid()

    def parent_gone(signum: int, _frame: object) -> None:
        if os.getpid() == lane:  # (a process the lane forked inherits the handler: the default for it)
            os.killpg(0, signal.SIGKILL)
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)

    signal.signal(signal.SIGTERM, parent_gone)
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # it died before the signal was asked for
        os.killpg(0, signal.SIGKILL)


def _run_job(name: str, folder: Path) -> None:
    try:
        outcome = pickle.dumps(("ok", JOBS[name](folder)))  # (a result that cannot be pickled fails its job only)
    except BaseException:  # noqa: BLE001 - handed to the readers, who fail with it
        outcome = pickle.dumps(("error", traceback.format_exc()))
    partial = folder / (RESULT + ".part")
    partial.write_bytes(outcome)
    partial.rename(folder / RESULT)


_lane: _Lane | None = None
_done_here: dict[str, Path] = {}  # in the lane: the jobs it has run (a later job may read an earlier one's)


def start(items: list, tmp_path_factory) -> None:
    """Start the lane with every registered job some collected item reads, first-read first."""
    global _lane
    first: dict[str, int] = {}
    for index, item in enumerate(items):
        for name in JOBS.keys() & set(getattr(item, "fixturenames", ())):
            first.setdefault(name, index)
    registered = list(JOBS)
    order = sorted(first, key=lambda name: (first[name], registered.index(name)))
    if not order or not forked_cli.single_threaded():
        return
    folders = {name: tmp_path_factory.mktemp(name) for name in order}
    _lane = _Lane(order, folders, tmp_path_factory.mktemp("background-cache"))


def stop() -> None:
    global _lane
    if _lane is not None:
        _lane.stop()
        _lane.child.close()
        _lane = None


def result(name: str, tmp_path_factory) -> Any:
    """Job ``name``'s result: from the lane (waiting for it if needed), else run here and now."""
    if name in _done_here:
        folder = _done_here[name]
    elif _lane is None or name not in _lane.order:
        folder = tmp_path_factory.mktemp(name)
        _run_job(name, folder)
        _done_here[name] = folder
    else:
        _lane.wait_for(name)
        folder = _lane.folders[name]
    status, value = pickle.loads((folder / RESULT).read_bytes())
    if status == "error":
        raise AssertionError(f"the run behind fixture {name} failed:\n{value}")
    return value
