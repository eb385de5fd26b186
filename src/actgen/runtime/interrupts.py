"""Hold Ctrl-C and SIGTERM back while a child process is started and registered for clean-up.

An interrupt raised inside ``subprocess.Popen`` (its wait for the child's exec) or just after it
returns leaves a child that nothing reaps: the run exits 130 while its cell process lives on,
holding the terminal's output open. In ``deferred_interrupts`` such a signal is only noted; it is
delivered (the handler it would have met is called) when the block ends, after the child is known.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager

DEFERRED = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Run the block with SIGINT and SIGTERM noted, not raised; then deliver the first one noted.
    Off the main thread (where ``signal.signal`` refuses, and no signal is handled) it only runs it."""
    arrived: list[int] = []
    previous: dict[int, object] = {}
    try:
        for signum in DEFERRED:
            previous[signum] = signal.signal(signum, lambda signum, frame: arrived.append(signum))
    except ValueError:  # "signal only works in main thread of the main interpreter"
        pass
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)  # type: ignore[arg-type]
        if arrived:
            _deliver(arrived[0], previous[arrived[0]])


def _deliver(signum: int, handler: object) -> None:
    """What the signal would have done at once: its Python handler, or its default action."""
    if callable(handler):
        handler(signum, None)
    elif handler == signal.SIG_DFL:
        signal.raise_signal(signum)
