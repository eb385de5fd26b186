"""Random small models: the reduced searches agree with the brute-force reference explorer."""

from __future__ import annotations

import pytest

from actgen.verify import Verifier
from actgen.verify.build import build_net
from actgen.verify.stubborn import explore_stubborn

BOUND = 20_000


def _summary(library, method, guards="auto"):
    result = Verifier(library, method, BOUND, guards).verify("main")
    kinds = {f.kind for f in result.findings}
    dead = {
        e
        for f in result.findings
        if f.kind in ("dead_node", "unmatched_signal") and "never" in f.message
        for e in f.elements
    }
    return result.verdict, kinds, dead, "more than" in result.note


@pytest.mark.parametrize("guards", ["free", "auto"])  # the generator's guards read the int parameter c
def test_verdicts_and_kinds_agree_with_brute_force(random_libraries, brute_force, guards):
    compared = 0
    seen_kinds: set[str] = set()
    for number, library in enumerate(random_libraries):
        with brute_force.behind_the_verifier():  # a net the other guard reading searched is not searched again
            reference = _summary(library, "full", guards)
        if reference[0] == "inconclusive" or reference[3]:
            continue  # a search cut short proves no livelock or dead node: nothing to compare
        compared += 1
        seen_kinds |= reference[1]
        for method in ("auto", "explicit"):
            assert _summary(library, method, guards) == reference, f"model {number}, method {method}, guards {guards}"
    assert compared >= 500
    # the generator reaches every kind, so the agreement covers every kind
    assert seen_kinds == {
        "deadlock",
        "livelock",
        "improper_completion",
        "unsafe",
        "dead_node",
        "lane_conflict",
        "unmatched_signal",
    }


def test_stubborn_sets_keep_every_deadlock(random_libraries, brute_force):
    compared = with_deadlock = 0
    saved = 0
    for number, library in enumerate(random_libraries):
        net = build_net(library, library.get("main"))
        full = brute_force(net, BOUND)  # the reference search of the net the guards tests searched
        if not full.complete:
            continue
        reduced = explore_stubborn(net, BOUND)
        assert reduced.complete
        assert reduced.terminals == full.terminals, f"model {number}"
        assert bool(reduced.deadlocks) == bool(full.deadlocks), f"model {number}"
        compared += 1
        with_deadlock += bool(full.deadlocks)
        saved += full.states - reduced.states
    assert compared >= 500 and with_deadlock >= 20
    assert saved > 0  # the reduction does store fewer markings
