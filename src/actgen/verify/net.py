"""The Petri net the verifier searches: places, transitions and behaviour trees.

A net is built once from an activity (``actgen.verify.build``) and then only reduced
(``actgen.verify.reduce``), never edited by the explorers. Every transition carries a tree of the
original firings it stands for, so a trace found in a reduced net expands to node firings of the
model, and every place remembers the edge it came from, so findings can point at file:line.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from actgen.errors import SourceLocation

EDGE, START, CHANNEL, DONE, RUNNING = "edge", "start", "channel", "done", "running"
STUCK = "stuck"  # a decision's token when no branch guard holds (data-aware guards only)


@dataclass(slots=True)
class Place:
    name: str
    kind: str  # EDGE | START | CHANNEL | DONE | RUNNING | STUCK
    element: str  # qualified element shown to users, e.g. "pick_block1/split->clear_view"
    target: str | None = None  # qualified node that consumes it (the node a token waits at)
    loc: SourceLocation = field(default_factory=SourceLocation)


# --- behaviour trees: what a (reduced) transition does, in original firings ---------------------


class Tree:
    """Base of the trees; ``Leaf`` is one original firing."""

    def leaves(self) -> Iterator[Leaf]:
        raise NotImplementedError

    def linear(self) -> list[int]:
        """One valid firing order of the original transitions."""
        raise NotImplementedError

    def prefix(self, target: Tree) -> list[int] | None:
        """The firings that lead from this tree's start to just before ``target``."""
        raise NotImplementedError


@dataclass(eq=False)
class Leaf(Tree):
    transition: int  # index in the base net

    def leaves(self) -> Iterator[Leaf]:
        yield self

    def linear(self) -> list[int]:
        return [self.transition]

    def prefix(self, target: Tree) -> list[int] | None:
        return [] if target is self else None


@dataclass(eq=False)
class _Composite(Tree):
    """A tree over child trees; the kinds differ in order and in how a prefix is found."""

    children: list[Tree]

    def leaves(self) -> Iterator[Leaf]:
        for child in self.children:
            yield from child.leaves()

    def linear(self) -> list[int]:
        return [t for child in self.children for t in child.linear()]

    def prefix(self, target: Tree) -> list[int] | None:
        """Independent children: the target's prefix is its own child's (the others wait)."""
        if target is self:
            return []
        for child in self.children:
            inner = child.prefix(target)
            if inner is not None:
                return inner
        return None


@dataclass(eq=False)
class Seq(_Composite):
    """Children in sequence: everything before the target's child fires first."""

    def prefix(self, target: Tree) -> list[int] | None:
        if target is self:
            return []
        done: list[int] = []
        for child in self.children:
            inner = child.prefix(target)
            if inner is not None:
                return done + inner
            done.extend(child.linear())
        return None


@dataclass(eq=False)
class Par(_Composite):
    """Independent branches (a fork's lanes); their firings interleave freely."""


@dataclass(eq=False)
class Choice(_Composite):
    """Alternatives with the same effect (decision branches that meet again)."""

    def linear(self) -> list[int]:
        return self.children[0].linear()


@dataclass(frozen=True)
class InnerConflict:
    """Two actions of one lane in different branches of a ``Par`` node: found by structure."""

    par: Par
    first: Leaf
    second: Leaf
    lane: str


@dataclass(slots=True)
class Transition:
    label: str  # what a trace shows: qualified node id, "->target" for a choice
    node: str | None  # qualified node id it belongs to (None for call bookkeeping)
    pre: dict[int, int]
    post: dict[int, int]
    reset: frozenset[int] = frozenset()  # places emptied when it fires (an activity final)
    inhibit: frozenset[int] = frozenset()  # places that must be empty (a callee has finished)
    lanes: tuple[tuple[str, Leaf], ...] = ()  # sequential lanes it occupies, with the leaf
    tree: Tree | None = None
    conflicts: tuple[InnerConflict, ...] = ()
    final: bool = False  # an activity final: tokens left in ``reset`` are improper completion

    @property
    def plain(self) -> bool:
        return not self.reset and not self.inhibit and not self.final


@dataclass(slots=True)
class NodeInfo:
    """What a finding says about a node: where it is and through which calls it is reached."""

    id: str  # qualified: call node ids, then the node id
    kind: str
    lane: str | None
    loc: SourceLocation
    call_path: str  # activity names from the verified activity down, "assembly/pick_localized/pick"
    signal: str | None = None


@dataclass
class Net:
    activity: str
    places: list[Place] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)
    initial: dict[int, int] = field(default_factory=dict)
    done: int = -1
    nodes: dict[str, NodeInfo] = field(default_factory=dict)
    sequential_lanes: frozenset[str] = frozenset()
    derived: dict = field(default_factory=dict, repr=False, compare=False)  # what is computed from the net once

    def add_place(self, place: Place) -> int:
        self.places.append(place)
        return len(self.places) - 1

    def add_transition(self, transition: Transition) -> int:
        self.transitions.append(transition)
        index = len(self.transitions) - 1
        if transition.tree is None:
            leaf = Leaf(index)
            transition.tree = leaf
            transition.lanes = tuple((lane, leaf) for lane, _ in transition.lanes)
        return index

    @property
    def channels(self) -> frozenset[int]:
        return frozenset(i for i, p in enumerate(self.places) if p.kind == CHANNEL)

    def producers(self) -> dict[int, list[int]]:
        table: dict[int, list[int]] = {i: [] for i in range(len(self.places))}
        for index, t in enumerate(self.transitions):
            for place in t.post:
                table[place].append(index)
        return table

    def consumers(self) -> dict[int, list[int]]:
        table: dict[int, list[int]] = {i: [] for i in range(len(self.places))}
        for index, t in enumerate(self.transitions):
            for place in t.pre:
                table[place].append(index)
        return table

    def fire(self, marking: dict[int, int], index: int) -> dict[int, int]:
        """The marking after firing transition ``index`` (checked: raises if not enabled)."""
        result = dict(marking)
        self.fire_in_place(result, index)
        return result

    def fire_in_place(self, marking: dict[int, int], index: int) -> None:
        """Fire ``index`` on ``marking`` itself (checked): a replay of a long trace costs the
        places each step touches, not a copy of the whole marking per step. Empty places are
        removed, so the marking stays as small as the tokens on it."""
        t = self.transitions[index]
        if any(marking.get(p, 0) < w for p, w in t.pre.items()) or any(marking.get(p, 0) for p in t.inhibit):
            raise ValueError(f"transition {t.label!r} is not enabled")
        for p, w in t.pre.items():
            left = marking[p] - w
            if left:
                marking[p] = left
            else:
                del marking[p]
        for p in t.reset:
            marking.pop(p, None)
        for p, w in t.post.items():
            marking[p] = marking.get(p, 0) + w
