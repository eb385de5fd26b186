"""Activity (with its callees) to Petri net, after the fUML token rules the executor follows.

One place per edge between nodes (control and object flows alike: an action waits for its input
values too), a start place per initial node and per node without incoming edges, a channel place
per signal. Initial, decision and merge nodes are choices (one transition per incoming/outgoing
pair); fork, join and executable nodes take one token from every incoming edge and give one to
every outgoing edge. An activity final empties its activity (reset) and, at the top, marks the
``done`` place that ends the run; a flow final only consumes. A call either becomes one transition
(the callee is sound: ``summarise(callee)`` says so) or inlines a copy of the callee, started by
the call and finished when the callee's places are empty again.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from actgen.library import Library
from actgen.model.elements import Activity, Edge, Node, NodeKind, is_boundary_ref
from actgen.model.expr import ExpressionError, evaluate, free_names, parse
from actgen.verify.net import CHANNEL, DONE, EDGE, RUNNING, START, STUCK, Net, NodeInfo, Place, Transition

Summarise = Callable[[Activity], bool]


class GuardPlan(Protocol):
    """How decisions read their guards (``actgen.verify.guards``); None: free choice."""

    def top_env(self, activity: Activity) -> dict: ...

    def callee_env(self, caller: Activity, call: Node, outer: dict, callee: Activity, prefix: str) -> dict: ...

    def branches(
        self, qid: str, node: Node, activity: Activity, env: dict, edges: list[Edge]
    ) -> tuple[list[Edge], bool]: ...

    def other_guards(self, qid: str, edges: list[Edge]) -> None: ...


FINALS = frozenset({NodeKind.FINAL, NodeKind.FLOW_FINAL})


def sequential_lanes(library: Library) -> frozenset[str]:
    """Lane names that run one action at a time: exempt only if every declaration is concurrent."""
    concurrent: dict[str, bool] = {}
    for activity in library.activities.values():
        for lane in activity.lanes:
            concurrent[lane.name] = concurrent.get(lane.name, True) and lane.concurrent
    return frozenset(name for name, flag in concurrent.items() if not flag)


def action_lanes(
    library: Library, activity: Activity, _seen: frozenset[str] = frozenset(), memo: dict | None = None
) -> frozenset[str]:
    """Lanes the actions of ``activity`` and of everything it calls occupy (``memo``: by name)."""
    key = ("lanes", activity.name)
    if memo is not None and key in memo:
        return memo[key]
    lanes = {n.lane for n in activity.nodes if n.kind is NodeKind.ACTION and n.lane}
    for node in activity.calls():
        callee = library.callee(node)
        if callee is not None and callee.name not in _seen:
            lanes |= action_lanes(library, callee, _seen | {activity.name}, memo)
    result = frozenset(lanes)
    if memo is not None and not _seen:  # a result cut short by a call cycle is not the whole answer
        memo[key] = result
    return result


def uses_signals(
    library: Library, activity: Activity, _seen: frozenset[str] = frozenset(), memo: dict | None = None
) -> bool:
    """``activity`` or something it calls sends or accepts a signal (``memo``: by name)."""
    key = ("signals", activity.name)
    if memo is not None and key in memo:
        return memo[key]
    result = any(n.kind in (NodeKind.SEND, NodeKind.ACCEPT) for n in activity.nodes) or any(
        uses_signals(library, callee, _seen | {activity.name}, memo)
        for node in activity.calls()
        if (callee := library.callee(node)) is not None and callee.name not in _seen
    )
    if memo is not None and not _seen:
        memo[key] = result
    return result


def constant_guard(edge: Edge) -> bool | None:
    """The value of a guard that reads no names ("true", "1 == 2"), else None (free choice)."""
    if edge.guard is None or edge.is_else:
        return None
    try:
        expr = parse(edge.guard)
        if free_names(expr):
            return None
        return bool(evaluate(expr, {}))
    except ExpressionError:
        return None


def decision_branches(edges: list[Edge]) -> list[Edge]:
    """Branches a decision can take: constant-false guards never, ``else`` not beside a constant true."""
    values = [constant_guard(e) for e in edges]
    always = any(v is True for v in values)
    return [e for e, v in zip(edges, values) if v is not False and not (always and e.is_else)]


@dataclass
class _Scope:
    prefix: str  # "" at the top, "call_id/" inside a callee
    call_path: str
    places: list[int] = field(default_factory=list)
    finals: list[Transition] = field(default_factory=list)
    activity: Activity | None = None
    env: dict = field(default_factory=dict)  # what guard names stand for (with a plan)


class _Builder:
    def __init__(self, library: Library, summarise: Summarise, plan: GuardPlan | None = None, memo: dict | None = None):
        self.library = library
        self.summarise = summarise
        self.plan = plan
        self.memo = {} if memo is None else memo  # what callees are, across builds (action_lanes)
        self.net: Net
        self.channels: dict[str, int] = {}

    def build(self, activity: Activity) -> Net:
        lanes = self.memo.get("sequential_lanes")
        if lanes is None:
            lanes = self.memo["sequential_lanes"] = sequential_lanes(self.library)
        self.net = Net(activity=activity.name, sequential_lanes=lanes)
        self.net.done = self.net.add_place(Place("done", DONE, f"{activity.name}:done"))
        scope = _Scope("", activity.name)
        if self.plan is not None:
            scope.env = self.plan.top_env(activity)
        starts = self.activity(activity, scope, top=True)
        for place in starts:
            self.net.initial[place] = 1
        return self.net

    def place(self, scope: _Scope, place: Place) -> int:
        index = self.net.add_place(place)
        if place.kind != CHANNEL:
            scope.places.append(index)
        return index

    def channel(self, signal: str) -> int:
        if signal not in self.channels:
            self.channels[signal] = self.net.add_place(Place(f"signal:{signal}", CHANNEL, f"signal {signal}"))
        return self.channels[signal]

    def activity(self, activity: Activity, scope: _Scope, top: bool) -> list[int]:
        """Add one activity's places and transitions; returns its start places."""
        p = scope.prefix
        scope.activity = activity
        edge_place: dict[int, int] = {}
        incoming: dict[str, list[int]] = {n.id: [] for n in activity.nodes}
        outgoing: dict[str, list[int]] = {n.id: [] for n in activity.nodes}
        for index, edge in enumerate(activity.edges):
            if is_boundary_ref(edge.source) or is_boundary_ref(edge.target):
                continue
            if edge.source not in incoming or edge.target not in incoming:
                continue
            name = edge.describe()
            edge_place[index] = self.place(scope, Place(p + name, EDGE, p + name, p + edge.target, edge.loc))
            outgoing[edge.source].append(index)
            incoming[edge.target].append(index)
        starts: list[int] = []
        for node in activity.nodes:
            qid = p + node.id
            self.net.nodes[qid] = NodeInfo(qid, node.kind.value, node.lane, node.loc, scope.call_path, node.signal)
            ins = [edge_place[i] for i in incoming[node.id]]
            if not ins and node.kind not in FINALS:
                start = self.place(scope, Place(p + node.id + ":start", START, f"start of {qid}", qid, node.loc))
                starts.append(start)
                ins = [start]
            outs = [(activity.edges[i], edge_place[i]) for i in outgoing[node.id]]
            if self.plan is not None and node.kind is not NodeKind.DECISION:
                self.plan.other_guards(qid, [edge for edge, _ in outs])
            RULES.get(node.kind, _Builder.step)(self, _Site(node, qid, ins, outs, scope))
        for t in scope.finals:
            t.reset = frozenset(scope.places)
            t.final = True
            if top:
                t.post = {self.net.done: 1}
            self.transition(t)
        return starts

    # --- one rule per node kind (see RULES) ------------------------------------------------------

    def choice(self, site: _Site) -> None:
        """Initial, decision, merge: each token goes down one outgoing edge."""
        edges = [edge for edge, _ in site.outs]
        taken, stuck = edges, False
        if site.node.kind is NodeKind.DECISION:
            if self.plan is None:
                taken = decision_branches(edges)
            else:
                taken, stuck = self.plan.branches(site.qid, site.node, site.scope.activity, site.scope.env, edges)  # type: ignore[arg-type]
        for src in site.ins:
            for edge, place in site.outs:
                if any(edge is e for e in taken):
                    self.transition(
                        Transition(f"{site.qid}->{self.net.places[place].target}", site.qid, {src: 1}, {place: 1})
                    )
        if stuck:
            blocked = self.place(
                site.scope,
                Place(site.qid + ":stuck", STUCK, f"{site.qid} (no branch guard holds)", site.qid, site.node.loc),
            )
            for src in site.ins:
                self.transition(Transition(f"{site.qid}:no_branch", site.qid, {src: 1}, {blocked: 1}))

    def fork(self, site: _Site) -> None:
        for src in site.ins:
            self.transition(Transition(site.qid, site.qid, {src: 1}, {place: 1 for _, place in site.outs}))

    def final(self, site: _Site) -> None:
        """Activity final: its reset and end mark are added once the activity is complete."""
        site.scope.finals.extend(Transition(site.qid, site.qid, {src: 1}, {}) for src in site.ins)

    def flow_final(self, site: _Site) -> None:
        for src in site.ins:
            self.transition(Transition(site.qid, site.qid, {src: 1}, {}))

    def step(self, site: _Site) -> None:
        """Action, join, send, accept: one token from every incoming edge, one to every outgoing."""
        node = site.node
        pre = {i: 1 for i in site.ins}
        post = {place: 1 for _, place in site.outs}
        if node.kind is NodeKind.SEND and node.signal:
            post[self.channel(node.signal)] = 1
        if node.kind is NodeKind.ACCEPT and node.signal:
            pre[self.channel(node.signal)] = 1
        lanes: tuple = ()
        if node.kind is NodeKind.ACTION and node.lane in self.net.sequential_lanes:
            lanes = ((node.lane, None),)
        self.transition(Transition(site.qid, site.qid, pre, post, lanes=lanes))

    def call(self, site: _Site) -> None:
        callee = self.library.callee(site.node)
        if callee is None:
            return self.step(site)
        qid, ins, outs, scope = site.qid, site.ins, [place for _, place in site.outs], site.scope
        if self.summarise(callee):
            used = action_lanes(self.library, callee, memo=self.memo)
            lanes = tuple((lane, None) for lane in sorted(used & self.net.sequential_lanes))
            self.transition(Transition(qid, qid, {i: 1 for i in ins}, {o: 1 for o in outs}, lanes=lanes))
            return None
        inner = _Scope(qid + "/", f"{scope.call_path}/{callee.name}")
        if self.plan is not None:
            inner.env = self.plan.callee_env(scope.activity, site.node, scope.env, callee, inner.prefix)  # type: ignore[arg-type]
        running = self.place(scope, Place(qid + ":running", RUNNING, f"{qid} running", qid, site.node.loc))
        starts = self.activity(callee, inner, top=False)
        scope.places.extend(inner.places)
        self.transition(Transition(qid, qid, {i: 1 for i in ins}, {running: 1, **{s: 1 for s in starts}}))
        self.transition(
            Transition(qid + ":end", qid, {running: 1}, {o: 1 for o in outs}, inhibit=frozenset(inner.places))
        )
        return None

    def transition(self, t: Transition) -> int:
        return self.net.add_transition(t)


@dataclass
class _Site:
    """One node being translated: its places in and out, and the activity copy it is in."""

    node: Node
    qid: str
    ins: list[int]
    outs: list[tuple[Edge, int]]
    scope: _Scope


RULES: dict[NodeKind, Callable[[_Builder, _Site], None]] = {
    NodeKind.INITIAL: _Builder.choice,
    NodeKind.DECISION: _Builder.choice,
    NodeKind.MERGE: _Builder.choice,
    NodeKind.FORK: _Builder.fork,
    NodeKind.FINAL: _Builder.final,
    NodeKind.FLOW_FINAL: _Builder.flow_final,
    NodeKind.CALL: _Builder.call,
}  # every other kind (action, join, send, accept) is a plain step


def build_net(
    library: Library,
    activity: Activity,
    summarise: Summarise | None = None,
    plan: GuardPlan | None = None,
    memo: dict | None = None,
) -> Net:
    """The net of ``activity``; calls are inlined unless ``summarise(callee)`` is true; decisions
    are free choice unless a guard ``plan`` says which branches can be taken. ``memo`` keeps what
    the builds of one verification learn about callees (their lanes), so that a task calling a
    skill hundreds of times, built once per input region, walks each callee's calls once."""
    return _Builder(library, summarise or (lambda _callee: False), plan, memo).build(activity)
