"""``paused_gc(settle=True)`` (``Library.load``): what was made during the pause goes to the
collector's oldest generation instead of being scanned by the next young collection, and cyclic
garbage made then is still freed by a full collection (nothing is frozen for good)."""

from __future__ import annotations

import gc
import weakref

from actgen.gcpause import paused_gc
from actgen.library import Library


class _Cell:
    def __init__(self) -> None:
        self.other: _Cell | None = None


def test_settled_objects_are_in_the_oldest_generation_and_cycles_are_still_freed():
    assert gc.isenabled()
    with paused_gc(settle=True):
        kept = [[k] for k in range(2000)]
        first, second = _Cell(), _Cell()
        first.other, second.other = second, first  # a cycle, garbage once the names go
        probe = weakref.ref(first)
        del first, second
    assert gc.isenabled() and gc.get_freeze_count() == 0  # nothing left frozen
    oldest = {id(o) for o in gc.get_objects(generation=2)}
    assert all(id(item) in oldest for item in kept[:50])
    assert probe() is not None  # the young collections no longer see it ...
    gc.collect()
    assert probe() is None  # ... a full one frees it


def test_a_nested_pause_leaves_the_collector_to_the_outer_one(tmp_path):
    (tmp_path / "a.yaml").write_text("activity: a\nlayer: primitive\nnodes:\n  - {id: s, kind: initial}\n"
                                     "  - {id: d, kind: final}\nflow: [s, d]\n")  # fmt: skip
    gc.disable()
    try:
        library = Library.load(tmp_path)
        assert not gc.isenabled() and gc.get_freeze_count() == 0  # the outer pause decides
    finally:
        gc.enable()
    assert library.ok and list(library.activities) == ["a"]
