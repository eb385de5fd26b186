"""Pause Python's cyclic garbage collector around bulk work that builds many long-lived objects.

Loading a big library or running a long execution creates hundreds of thousands of objects and
frees few until the end; the collector would rescan the growing heap again and again (cost grew
quadratically). None of that work relies on the collector to free cycles, so it is paused for the
duration and restored afterwards (a nested pause leaves it as it found it).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def paused_gc(freeze: bool = False, settle: bool = False) -> Iterator[None]:
    """``freeze``: for a command that ends soon after (``simulate``, ``validate``): the objects
    made during the pause go to the collector's permanent generation instead of being scanned
    once more when it resumes (half a second for a 100,000-node model). Cyclic garbage made
    during the pause is then never collected, so long-running processes do not freeze.

    ``settle``: for work whose objects live on (a loaded library): when the pause ends, every
    tracked object moves to the oldest generation (``gc.freeze`` then ``gc.unfreeze``: a list
    splice, nothing scanned), where the next full collection finds any cycle among them as it
    would have anyway; without it the first young collection scanned them all (50-90 ms after
    loading 50,000 nodes). Objects from before the pause move with them."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            if freeze or settle:
                gc.freeze()
                if not freeze:
                    gc.unfreeze()
            gc.enable()
