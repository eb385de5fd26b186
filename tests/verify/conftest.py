"""Shared pieces of the verifier tests: a seeded generator of small random activity models.

Models are block-structured (sequence, fork/join, decision/merge, loops, signals between two
branches, calls of a random callee) and then mutated the ways real models go wrong: a join
replaced by a merge, a merge by a join, a branch into a flow final or an extra activity final,
constant guards, a signal nobody accepts. Models the library rejects are dropped.
"""

from __future__ import annotations

import contextlib
import copy
import pickle
import random
from collections.abc import Iterator
from pathlib import Path
from unittest import mock

import pytest

import actgen.verify.check
from actgen.errors import SourceLocation
from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind, Parameter
from actgen.verify.facts import Facts
from actgen.verify.net import Net
from actgen.verify.oracle import explore_full
from actgen.verify.packed import DEFAULT_MAX_TOKENS

DATA = Path(__file__).parent / "data"
LANES = ("r1", "r2", "par")  # "par" is a concurrent lane


class _Gen:
    def __init__(self, rng: random.Random, name: str, callee: str | None):
        self.rng, self.name, self.callee = rng, name, callee
        self.nodes: list[Node] = []
        self.edges: list[Edge] = []
        self.signals = 0

    def node(self, kind: NodeKind, **fields) -> str:
        node_id = f"n{len(self.nodes)}"
        if kind is NodeKind.ACTION:
            fields.setdefault("op", "work")
        self.nodes.append(
            Node(
                id=node_id,
                kind=kind,
                lane=fields.pop("lane", self.rng.choice(LANES)),
                loc=SourceLocation("gen", len(self.nodes) + 1),
                **fields,
            )
        )
        return node_id

    def edge(self, source: str, target: str, guard: str | None = None) -> None:
        self.edges.append(
            Edge(source=source, target=target, guard=guard, loc=SourceLocation("gen", 100 + len(self.edges)))
        )

    def guards(self, count: int) -> list[str]:
        if self.rng.random() < 0.15:
            return ["true"] + ["false"] * (count - 1)
        return [f"c == {i}" for i in range(count - 1)] + ["else"]

    def block(self, depth: int) -> tuple[str, str]:
        """A block with one entry and one exit node; returns (entry, exit)."""
        r = self.rng.random()
        if depth <= 0 or r < 0.3:
            if self.callee and self.rng.random() < 0.3:
                node = self.node(NodeKind.CALL, behavior=self.callee)
                return node, node
            node = self.node(NodeKind.ACTION)
            return node, node
        if r < 0.45:
            a, b = self.block(depth - 1), self.block(depth - 1)
            self.edge(a[1], b[0])
            return a[0], b[1]
        if r < 0.65:
            return self.split(depth, NodeKind.FORK, NodeKind.MERGE if self.rng.random() < 0.15 else NodeKind.JOIN)
        if r < 0.82:
            return self.split(depth, NodeKind.DECISION, NodeKind.JOIN if self.rng.random() < 0.12 else NodeKind.MERGE)
        if r < 0.92:
            return self.loop(depth)
        return self.signal()

    def split(self, depth: int, opener: NodeKind, closer: NodeKind) -> tuple[str, str]:
        first, last = self.node(opener), self.node(closer)
        count = self.rng.choice((2, 2, 3))
        guards = self.guards(count) if opener is NodeKind.DECISION else [None] * count
        for guard in guards:
            if self.rng.random() < 0.1:
                self.edge(first, self.node(NodeKind.FLOW_FINAL), guard)
                continue
            entry, exit_ = self.block(depth - 1)
            self.edge(first, entry, guard)
            self.edge(exit_, last)
        if len([e for e in self.edges if e.target == last]) < 2:
            self.edge(first, last, None if opener is NodeKind.FORK else "false")
        return first, last

    def loop(self, depth: int) -> tuple[str, str]:
        again, test, out = self.node(NodeKind.MERGE), self.node(NodeKind.DECISION), self.node(NodeKind.MERGE)
        entry, exit_ = self.block(depth - 1)
        self.edge(again, entry)
        self.edge(exit_, test)
        back, leave = ("true", "false") if self.rng.random() < 0.1 else ("c == 0", "else")
        self.edge(test, again, back)
        self.edge(test, out, leave)
        return again, out

    def signal(self) -> tuple[str, str]:
        self.signals += 1
        name = f"s{self.signals}"
        fork, join = self.node(NodeKind.FORK), self.node(NodeKind.JOIN)
        send = self.node(NodeKind.SEND, signal=name)
        accept = self.node(NodeKind.ACCEPT, signal=name if self.rng.random() < 0.85 else name + "x")
        before, after = self.node(NodeKind.ACTION), self.node(NodeKind.ACTION)
        self.edge(fork, before)
        self.edge(before, send)
        self.edge(send, join)
        self.edge(fork, accept)
        self.edge(accept, after)
        self.edge(after, join)
        return fork, join

    def activity(self, depth: int) -> Activity:
        start = self.node(NodeKind.INITIAL)
        entry, exit_ = self.block(depth)
        self.edge(start, entry)
        end = self.node(NodeKind.FLOW_FINAL if self.rng.random() < 0.1 else NodeKind.FINAL)
        self.edge(exit_, end)
        actions = [n.id for n in self.nodes if n.kind is NodeKind.ACTION]
        if actions and self.rng.random() < 0.15:
            self.edge(self.rng.choice(actions), self.node(self.rng.choice((NodeKind.FINAL, NodeKind.FLOW_FINAL))))
        lanes = (Lane(name="r1"), Lane(name="r2"), Lane(name="par", concurrent=True))
        return Activity(
            name=self.name,
            layer=Layer.PRIMITIVE,
            parameters=(Parameter(name="c", type="int"),),
            lanes=lanes,
            nodes=tuple(self.nodes),
            edges=tuple(self.edges),
            loc=SourceLocation("gen", 1),
        )


def random_library(seed: int) -> Library | None:
    """A library of one random model (and maybe a random callee), or None if it is ill-formed."""
    rng = random.Random(seed)
    activities = []
    callee = None
    if rng.random() < 0.2:
        activities.append(_Gen(rng, "callee", None).activity(1))
        callee = "callee"
    activities.append(_Gen(rng, "main", callee).activity(rng.choice((1, 2, 2, 3))))
    library = Library.from_activities(activities)
    return library if library.ok else None


@pytest.fixture(scope="session")
def random_libraries() -> list[Library]:
    found: list[Library] = []
    seed = 0
    while len(found) < 620:
        library = random_library(seed)
        seed += 1
        if library is not None:
            found.append(library)
    return found


@pytest.fixture(scope="session")
def data_library() -> Library:
    return Library.load(DATA)


class BruteForce:
    """``explore_full`` answered once per net: the random-model tests compare every method with
    the reference on the same 620 models (free and data guards, the stubborn sets, the fast
    search, PNML), and most of them search the very same inlined net; the brute-force search is
    most of their cost. A net is the same when its pickled structure is byte for byte the same
    (what a search caches on it, ``derived``, left out); each caller gets its own copy."""

    def __init__(self) -> None:
        self.answers: dict[tuple[bytes, int, int], Facts] = {}
        self.searched = 0

    def __call__(self, net: Net, max_states: int = 1_000_000, max_tokens: int = DEFAULT_MAX_TOKENS) -> Facts:
        shape = (net.activity, net.places, net.transitions, net.initial, net.done, net.nodes, net.sequential_lanes)
        key = (pickle.dumps(shape), max_states, max_tokens)
        if key not in self.answers:
            self.searched += 1
            self.answers[key] = explore_full(net, max_states, max_tokens)
        return copy.deepcopy(self.answers[key])

    @contextlib.contextmanager
    def behind_the_verifier(self) -> Iterator[None]:
        """``Verifier(..., "full")`` searching through this memo while the block runs."""
        with mock.patch.object(actgen.verify.check, "explore_full", self):
            yield


@pytest.fixture(scope="session")
def brute_force() -> BruteForce:
    return BruteForce()
