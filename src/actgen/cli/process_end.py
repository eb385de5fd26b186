"""The end of an ``actgen`` process: the exit code, without taking the heap apart first.

A normal interpreter exit frees every object one by one: after a ``simulate`` of 100,000 nodes
that is a tenth of a second of CPU spent on memory the kernel takes back at once anyway. For the
commands that only read models and write closed files or standard output, the process ends with
``os._exit`` once everything a normal exit would still do has been done: the ``atexit`` handlers
(logging, multiprocessing, weakref finalizers) have run and both standard streams are flushed.
Anything else (another thread still running, a stream that cannot be flushed) takes the normal
exit, which reports it as it always has.
"""

from __future__ import annotations

import atexit
import os
import sys

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import NoReturn

# Commands whose files are written and closed before ``run`` returns (atomic renames, ``with``
# blocks) and that start no server or simulator: nothing is left for the heap's teardown to do.
QUICK_EXIT_COMMANDS = frozenset({"validate", "simulate", "verify", "generate"})


def end_process(code: int, command: str | None) -> NoReturn:
    """Exit with ``code``; quickly (``os._exit``) when ``command`` allows it and nothing else is
    running, else through ``SystemExit`` as a plain interpreter exit."""
    if command in QUICK_EXIT_COMMANDS and not _other_threads() and _finished():
        os._exit(code)
    raise SystemExit(code)


def _other_threads() -> bool:
    """Whether a thread besides this one runs (a process that never imported ``threading``,
    as a small ``validate``, started none: it is not imported to ask)."""
    threading = sys.modules.get("threading")
    return threading is not None and threading.active_count() > 1


def _finished() -> bool:
    """Run what a normal exit runs before the teardown: the ``atexit`` handlers (a failing one is
    printed and the others still run, as at a normal exit), then the flush of both streams; False
    when a stream cannot be flushed (the normal exit then reports it in its usual way)."""
    atexit._run_exitfuncs()  # noqa: SLF001 - the interpreter's own exit step, run once here (it clears them)
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except BaseException:  # noqa: BLE001 - e.g. a closed pipe: the normal exit reports it as before
            return False
    return True
