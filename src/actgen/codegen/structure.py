"""Recover structured control flow (sequence, if/else, do-while loop, fork/join) from a graph.

Done once per activity; both the robot-side inliner and the Python lowering read the result.
A decision's branches end where they meet again (their nearest common node, usually a merge) or
in a final node; a fork's branches end at their join. Graphs that do not decompose this way (a
join fed from two different forks, an activity final inside a loop) are refused with the node
named, since no switch-case program could express them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from actgen import graphs
from actgen.errors import Diagnostic, ModelError
from actgen.model.elements import EXECUTABLE_KINDS, FINAL_KINDS, Activity, Edge, EdgeKind, NodeKind


@dataclass(frozen=True)
class SStep:
    node: str


@dataclass(frozen=True)
class SIf:
    branches: tuple[tuple[Edge, SBlock], ...]  # in model order, the else branch last


@dataclass(frozen=True)
class SLoop:
    body: SBlock
    back_edge: Edge  # the decision's edge that repeats the loop
    exit_edge: Edge
    back: SBlock


@dataclass(frozen=True)
class SPar:
    branches: tuple[SBlock, ...]


SItem = SStep | SIf | SLoop | SPar
SBlock = tuple[SItem, ...]

MAX_ITEMS = 100_000


def structure(activity: Activity) -> SBlock:
    """The structured body of ``activity``; raises ModelError naming the node that breaks it."""
    return _Structurer(activity).run()


class _Structurer:
    def __init__(self, activity: Activity):
        self.activity = activity
        self.count = 0
        self.loop_depth = 0

    def fail(self, node_id: str, message: str) -> ModelError:
        node = self.activity.node_map.get(node_id)
        loc = node.loc if node is not None else self.activity.loc
        return ModelError([Diagnostic("codegen-structure", f"{self.activity.name}: {message}", loc, node_id)])

    @cached_property
    def succ(self) -> dict[str, list[Edge]]:
        table: dict[str, list[Edge]] = {n.id: [] for n in self.activity.nodes}
        for edge in self.activity.edges:
            if edge.kind is EdgeKind.CONTROL and edge.source in table and edge.target in table:
                table[edge.source].append(edge)
        return table

    @cached_property
    def back_pairs(self) -> set[tuple[str, str]]:
        """The (source, target) pairs of the edges closing a cycle in one depth-first search from
        the initial nodes (a labelled DFS from a root joined to every initial node; a non-tree
        edge into a node still on the search path is a back edge). Edges are tested by their
        pair: hashing an ``Edge`` hashes all its fields, a quarter of the lowering's time."""
        pairs = [(e.source, e.target) for edges in self.succ.values() for e in edges]
        return graphs.back_edges(self.succ, self.initials, pairs)  # type: ignore[return-value]

    def is_back(self, edge: Edge) -> bool:
        return (edge.source, edge.target) in self.back_pairs

    @cached_property
    def back_edges(self) -> list[Edge]:
        """The back edges, in model order."""
        return [e for edges in self.succ.values() for e in edges if self.is_back(e)]

    @cached_property
    def forward_graph(self) -> dict[str, list[str]]:
        """Successors on the edges that are not back edges (the loops cut), in edge order."""
        pairs = ((e.source, e.target) for edges in self.succ.values() for e in edges if not self.is_back(e))
        return graphs.adjacency(self.succ, pairs)

    @cached_property
    def initials(self) -> list[str]:
        return [n.id for n in self.activity.nodes if n.kind is NodeKind.INITIAL]

    def forward(self, node_id: str) -> list[Edge]:
        return [e for e in self.succ[node_id] if not self.is_back(e)]

    def run(self) -> SBlock:
        if not self.initials:
            raise self.fail(self.activity.name, "no initial node to generate code from")
        for edge in self.back_edges:
            if self.activity.node(edge.target).kind is not NodeKind.MERGE:
                raise self.fail(edge.target, "a loop must start at a merge node (do-while form)")
        if len(self.initials) == 1:
            return self.walk(self.initials[0], None)
        return (SPar(tuple(self.walk(i, None) for i in self.initials)),)

    def reach_order(self, start: str, stop: str | None) -> list[str]:
        """The nodes ``start`` reaches on forward edges, breadth first, not going past ``stop``."""
        return graphs.reach_order(self.forward_graph, start, lambda node: node != stop)  # type: ignore[return-value]

    def meeting(self, starts: list[str], stop: str | None) -> str | None:
        """The nearest node that every branch reaches (None: the branches never meet again)."""
        orders = [self.reach_order(s, stop) for s in starts]
        others = [set(o) for o in orders[1:]]
        return next((n for n in orders[0] if all(n in s for s in others)), None)

    def walk(self, start: str | None, stop: str | None) -> SBlock:
        items: list[SItem] = []
        node_id = start
        while node_id is not None and node_id != stop:
            self.count += 1
            if self.count > MAX_ITEMS:
                raise self.fail(node_id, "control flow does not decompose into sequences, branches and loops")
            node = self.activity.node(node_id)
            if node.kind is NodeKind.MERGE and any(self.is_back(e) for e in self.incoming_control(node_id)):
                loop, node_id = self.loop(node_id)
                items.append(loop)
                continue
            if node.kind in FINAL_KINDS:
                if self.loop_depth:
                    raise self.fail(
                        node_id, "a final node inside a loop cannot be generated (the loop would have no way to end it)"
                    )
                return tuple(items)
            if node.kind is NodeKind.JOIN:
                raise self.fail(
                    node_id, "join reached outside the fork it belongs to: the fork/join nesting is not structured"
                )
            if node.kind in EXECUTABLE_KINDS:
                items.append(SStep(node_id))
            if node.kind is NodeKind.DECISION:
                node_id = self.decision(node_id, stop, items)
                continue
            edges = self.forward(node_id)
            if len(edges) <= 1:
                node_id = edges[0].target if edges else None
                continue
            node_id = self.fork(node_id, [e.target for e in edges], stop, items)
        return tuple(items)

    def incoming_control(self, node_id: str) -> list[Edge]:
        return [e for e in self.activity.incoming(node_id) if e.kind is EdgeKind.CONTROL]

    def decision(self, node_id: str, stop: str | None, items: list[SItem]) -> str | None:
        edges = list(self.forward(node_id))
        edges.sort(key=lambda e: e.is_else)
        meet = self.meeting([e.target for e in edges], stop)
        branches = tuple((e, self.walk(e.target, meet)) for e in edges)
        items.append(SIf(branches))
        return meet

    def fork(self, node_id: str, targets: list[str], stop: str | None, items: list[SItem]) -> str | None:
        meet = self.meeting(targets, stop)
        items.append(SPar(tuple(self.walk(t, meet) for t in targets)))
        if meet is not None and self.activity.node(meet).kind is NodeKind.JOIN:
            after = self.forward(meet)
            if len(after) > 1:
                return self.fork(meet, [e.target for e in after], stop, items)
            return after[0].target if after else None
        return meet

    def loop(self, header: str) -> tuple[SLoop, str | None]:
        backs = [e for e in self.incoming_control(header) if self.is_back(e)]
        if len(backs) != 1:
            raise self.fail(
                header, f"a loop must repeat from exactly one place; {len(backs)} edges return to this merge"
            )
        back = backs[0]
        decision = back.source
        path_back: list[str] = []
        while self.activity.node(decision).kind is not NodeKind.DECISION:
            preds = [e.source for e in self.incoming_control(decision)]
            if len(preds) != 1 or decision == header:
                raise self.fail(header, "a loop must repeat through one decision (do-while form)")
            path_back.append(decision)
            decision = preds[0]
        edges = self.forward(decision) + [e for e in self.succ[decision] if self.is_back(e)]
        if len(edges) != 2:
            raise self.fail(decision, "a loop's decision needs exactly two branches (repeat and exit)")
        first = path_back[-1] if path_back else header
        repeat = next(e for e in edges if e.target == first)
        leave = next(e for e in edges if e is not repeat)
        nexts = self.forward(header)
        if len(nexts) != 1:
            raise self.fail(header, "a loop's merge node must have one outgoing edge")
        self.loop_depth += 1
        body = self.walk(nexts[0].target, decision) if nexts[0].target != decision else ()
        back_block = self.walk(repeat.target, header) if repeat.target != header else ()
        self.loop_depth -= 1
        return SLoop(body, repeat, leave, back_block), leave.target
