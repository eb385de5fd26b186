"""The fast explicit search (``explore``) against the brute-force reference (``explore_full``), fact
by fact: the fast loop takes shortcuts (a marking as its own mask of marked places, lanes checked
only where a firing put a token, transitions turned fast after their first firing) that must not
change a single count, terminal marking or finding."""

from __future__ import annotations

import importlib.util
import random
from pathlib import Path

import pytest

from actgen.errors import SourceLocation
from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind
from actgen.verify.build import build_net
from actgen.verify.explore import explore
from actgen.verify.facts import Facts
from actgen.verify.net import CHANNEL, DONE, EDGE, RUNNING, Net, Place, Transition
from actgen.verify.oracle import explore_full
from actgen.verify.packed import mask
from actgen.verify.reduce import reduce_net

ROOT = Path(__file__).resolve().parents[2]


def _fork_join(lanes: int, variant: str = "sound") -> Library:
    spec = importlib.util.spec_from_file_location("bench_verify", ROOT / "benchmarks" / "bench_verify.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module.fork_join(lanes, 5, variant)


def _facts(facts: Facts) -> dict:
    """What both searches must agree on (traces may differ: the reference keeps other parents)."""
    return {
        "states": facts.states,
        "complete": facts.complete,
        "limit": facts.limit,
        "terminals": facts.terminals,
        "deadlocks": len(facts.deadlocks),
        "fired": set(facts.fired),
        "unsafe": set(facts.unsafe),
        "improper": set(facts.improper),
        "conflicts": set(facts.conflicts),
        "leftover": set(facts.leftover),
        "livelock": facts.livelock is not None,
    }


def _agree(net: Net, max_states: int = 20_000, full=explore_full) -> Facts:
    fast = explore(net, max_states)
    assert _facts(fast) == _facts(full(net, max_states))
    return fast


@pytest.mark.parametrize("lanes", [1, 2, 3, 4])
def test_fork_join_explores_every_interleaving_of_its_lanes(lanes):
    library = _fork_join(lanes)
    facts = _agree(build_net(library, library.get("fj")))
    # each lane is at one of 6 places (5 actions, the join); plus start, split, both ends
    assert facts.states == 6**lanes + 4 and facts.complete
    assert not facts.deadlocks and not facts.unsafe and not facts.improper and len(facts.terminals) == 1


@pytest.mark.parametrize("variant", ["deadlock", "improper", "unsafe"])
def test_broken_fork_joins_agree_with_the_brute_force(variant):
    library = _fork_join(3, variant)
    net = build_net(library, library.get("fj"))
    facts = _agree(net)
    assert facts.deadlocks or facts.improper or facts.unsafe
    _agree(reduce_net(net))


def test_a_state_bound_stops_both_searches_at_the_same_count():
    library = _fork_join(3)
    facts = _agree(build_net(library, library.get("fj")), max_states=100)
    assert facts.states == 100 and not facts.complete and "more than 100 states" in facts.limit


def test_random_models_agree_with_the_brute_force_fact_by_fact(random_libraries, brute_force):
    compared = with_conflict = 0
    for library in random_libraries[:300]:
        net = build_net(library, library.get("main"))
        facts = _agree(net, full=brute_force)  # the reference search, shared with test_verify_random.py
        compared += facts.complete
        with_conflict += bool(facts.conflicts)
    assert compared >= 250 and with_conflict >= 20  # the lane check found conflicts, like the reference


def test_models_with_inlined_calls_agree_with_the_brute_force(data_library):
    inhibited = 0
    for activity in data_library.activities.values():
        net = build_net(data_library, activity)
        inhibited += any(t.inhibit for t in net.transitions)
        _agree(net)
    assert inhibited >= 2  # a call's end waits for its callee to be empty: the inhibitor arcs


def _queued_signals() -> Net:
    """Two signals sent before the receiver takes either: its channel holds two tokens."""
    kinds = {"start": NodeKind.INITIAL, "split": NodeKind.FORK, "both": NodeKind.JOIN, "done": NodeKind.FINAL}
    kinds |= {"send1": NodeKind.SEND, "send2": NodeKind.SEND, "take1": NodeKind.ACCEPT, "take2": NodeKind.ACCEPT}
    nodes = tuple(
        Node(
            id=name,
            kind=kind,
            lane="b" if name.startswith("take") else "a",
            signal="go" if kind in (NodeKind.SEND, NodeKind.ACCEPT) else None,
            loc=SourceLocation("queue", line),
        )
        for line, (name, kind) in enumerate(kinds.items(), 1)
    )
    chain = [("start", "split"), ("split", "send1"), ("send1", "send2"), ("send2", "both")]
    chain += [("split", "take1"), ("take1", "take2"), ("take2", "both"), ("both", "done")]
    activity = Activity(
        name="queue",
        layer=Layer.PRIMITIVE,
        lanes=(Lane(name="a"), Lane(name="b")),
        nodes=nodes,
        edges=tuple(Edge(source=s, target=t) for s, t in chain),
    )
    library = Library.from_activities([activity])
    assert library.ok
    return build_net(library, library.get("queue"))


def test_two_signals_on_a_channel_keep_the_receiver_enabled():
    net = _queued_signals()
    label = {t.label: i for i, t in enumerate(net.transitions)}
    marking = dict(net.initial)
    for name in ("start->split", "split", "send1", "send2"):
        marking = net.fire(marking, label[name])
    channel = next(p for p, place in enumerate(net.places) if place.kind == CHANNEL)
    assert marking[channel] == 2  # the marking the fast loop may not take as its own mask
    facts = _agree(net)
    assert facts.complete and not facts.deadlocks and not facts.leftover and not facts.unsafe


def test_masks_agree_with_shifted_sums_at_every_field_width():
    rng = random.Random(7)
    for bits in (8, 16, 32, 64, 128):
        for _ in range(50):
            places = rng.sample(range(400), rng.randint(1, 200))
            value = rng.choice((1, (1 << bits) - 1, 1 << (bits - 1), rng.randrange(1 << bits)))
            assert mask(places, value, bits) == sum(value << (bits * p) for p in places)


def test_a_lane_conflict_released_by_an_inhibitor_is_found():
    """An action that waits for a place to be empty becomes enabled beside its lane's other action
    by a firing that puts no token into the lane: the one case the lane check must not skip."""
    net = Net("inhibited")
    first, second, busy, done = (
        net.add_place(Place(name, kind, name))
        for name, kind in (("first", EDGE), ("second", EDGE), ("busy", RUNNING), ("done", DONE))
    )
    net.done = done
    net.initial = {first: 1, second: 1, busy: 1}
    a = net.add_transition(Transition("a", "a", {first: 1}, {}, inhibit=frozenset({busy}), lanes=(("arm", None),)))
    b = net.add_transition(Transition("b", "b", {second: 1}, {}, lanes=(("arm", None),)))
    net.add_transition(Transition("release", None, {busy: 1}, {}))
    facts = _agree(net)
    assert (a, b) in facts.conflicts
