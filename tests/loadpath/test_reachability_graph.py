"""The reachability checks walk an integer graph (node positions, ``Activity.index_of``) instead
of id tables; on random activities (ids repeated, edges to $parameters and unknown ids, send and
accept nodes with shared signals) they find exactly what networkx's descendants of the id graph
give: the same unreachable nodes and the same nodes that can reach no final, in node order."""

from __future__ import annotations

import networkx as nx
from hypothesis import given, settings
from hypothesis import strategies as st

from actgen.errors import SourceLocation
from actgen.model import wellformed
from actgen.model.elements import Activity, Edge, Layer, Node, NodeKind
from actgen.model.wellformed import check_reachability

KINDS = [
    NodeKind.INITIAL,
    NodeKind.FINAL,
    NodeKind.FLOW_FINAL,
    NodeKind.ACTION,
    NodeKind.MERGE,
    NodeKind.SEND,
    NodeKind.ACCEPT,
    NodeKind.SEND,
    NodeKind.ACCEPT,
]  # fmt: skip (signals: often)
IDS = [f"n{k}" for k in range(5)]
ENDS = [*IDS, "$p", "ghost"]

activities = st.builds(
    lambda nodes, edges: (nodes, edges),
    st.lists(st.tuples(st.sampled_from(IDS), st.sampled_from(KINDS), st.sampled_from(["s1", "s2", None])),
             min_size=1, max_size=9),
    st.lists(st.tuples(st.sampled_from(ENDS), st.sampled_from(ENDS)), max_size=16),
)  # fmt: skip


def _activity(nodes, edges) -> Activity:
    return Activity(
        name="a",
        layer=Layer.PRIMITIVE,
        nodes=tuple(
            Node(i, kind, signal=signal, loc=SourceLocation("m.yaml", line))
            for line, (i, kind, signal) in enumerate(nodes)
        ),
        edges=tuple(Edge(s, t) for s, t in edges),
    )


def _expected(activity: Activity) -> list[tuple[str, str, int | None]]:
    """The findings by the definition: walks of the id graph, signal links included."""
    known = {n.id for n in activity.nodes}
    kinds = [(n.id, n.kind, n.signal) for n in activity.nodes]
    forward = nx.DiGraph()
    forward.add_nodes_from(known)
    forward.add_edges_from((e.source, e.target) for e in activity.edges if e.source in known and e.target in known)
    for send, kind, signal in kinds:
        if kind is NodeKind.SEND and signal:
            forward.add_edges_from((send, a) for a, k, s in kinds if k is NodeKind.ACCEPT and s == signal)
    targets = {e.target for e in activity.edges}
    roots = {i for i, k, _ in kinds if k is NodeKind.INITIAL or (k is NodeKind.ACCEPT and i not in targets)}
    if not roots:
        return []
    reached = set(roots).union(*(nx.descendants(forward, r) for r in roots))
    found = [("unreachable", n.id, n.loc.line) for n in activity.nodes if n.id not in reached]
    finals = {i for i, k, _ in kinds if k in (NodeKind.FINAL, NodeKind.FLOW_FINAL)}
    if not finals:
        return [*found, ("no-final", "a", None)]
    can_finish = set(finals).union(*(nx.ancestors(forward, f) for f in finals))
    return found + [("no-path-to-final", n.id, n.loc.line) for n in activity.nodes
                    if n.id in reached and n.id not in can_finish]  # fmt: skip


@settings(max_examples=400, deadline=None)
@given(activities)
def test_reachability_finds_what_the_id_graph_gives(shape):
    activity = _activity(*shape)
    found = [(d.code, d.element, d.location.line) for d in check_reachability(activity)]
    assert found == _expected(activity)


def test_a_chain_with_a_dead_branch_and_a_trap():
    activity = _activity(
        [("start", NodeKind.INITIAL, None), ("a", NodeKind.ACTION, None), ("trap", NodeKind.ACTION, None),
         ("done", NodeKind.FINAL, None), ("dead", NodeKind.ACTION, None)],
        [("start", "a"), ("a", "done"), ("a", "trap"), ("dead", "done")],
    )  # fmt: skip
    assert [(d.code, d.element) for d in check_reachability(activity)] == [
        ("unreachable", "dead"),
        ("no-path-to-final", "trap"),
    ]


def test_a_signal_links_a_send_to_its_accepts_both_ways():
    """The accept waits on an edge from no node (not a root): only the send's signal reaches it;
    and the send's own lane ends nowhere: only through the accept can it finish."""
    activity = _activity(
        [("start", NodeKind.INITIAL, None), ("tell", NodeKind.SEND, "go"), ("hear", NodeKind.ACCEPT, "go"),
         ("done", NodeKind.FINAL, None), ("deaf", NodeKind.ACCEPT, "other")],
        [("start", "tell"), ("ghost", "hear"), ("hear", "done"), ("ghost", "deaf"), ("deaf", "done")],
    )  # fmt: skip
    assert [(d.code, d.element) for d in check_reachability(activity)] == [("unreachable", "deaf")]
    assert _expected(activity) == [("unreachable", "deaf", 4)]


# Signal links when one id sends or accepts several signals: the id is one node (the last of that
# id, as ``node_map``), and every signal it sends links it to the accepts of that signal. One link
# per signal, the last overwriting the others, made the accept of the first signal unreachable
# (found by the property test above).


def test_an_id_that_sends_two_signals_reaches_both_accepts():
    activity = _activity(
        [("wait", NodeKind.ACCEPT, "s2"), ("talk", NodeKind.SEND, "s2"), ("talk", NodeKind.SEND, "s1"),
         ("talk", NodeKind.ACCEPT, "s1"), ("done", NodeKind.FINAL, None)],
        [("wait", "wait"), ("wait", "done")],
    )  # fmt: skip
    assert [(d.code, d.element) for d in check_reachability(activity)] == []


def test_an_id_that_accepts_two_signals_can_finish_through_either_sender():
    activity = _activity(
        [("start", NodeKind.INITIAL, None), ("tell", NodeKind.SEND, "s1"), ("ask", NodeKind.SEND, "s2"),
         ("hear", NodeKind.ACCEPT, "s1"), ("hear", NodeKind.ACCEPT, "s2"), ("done", NodeKind.FINAL, None)],
        [("start", "tell"), ("start", "ask"), ("hear", "done")],
    )  # fmt: skip
    assert [(d.code, d.element) for d in check_reachability(activity)] == []


# A model written in flow order (each node but a root fed by an earlier one, each but a final
# feeding a later one) is found all reached and all finishing without a walk (``_in_flow_order``);
# the same findings as the walks, whatever extra edges, kinds and signals it holds.
ordered = st.integers(min_value=2, max_value=9).flatmap(
    lambda size: st.tuples(
        st.lists(st.tuples(st.sampled_from(KINDS), st.sampled_from(["s1", "s2", None])), min_size=size,
                 max_size=size),
        st.lists(st.integers(0, size - 1), min_size=size, max_size=size),
        st.lists(st.tuples(st.integers(0, size - 1), st.integers(0, size - 1)), max_size=6),
        st.booleans(),
    )
)  # fmt: skip


def _ordered_activity(kinds, picks, extra, finishing) -> Activity:
    size = len(kinds)
    nodes = [(f"n{i}", NodeKind.INITIAL if i == 0 else kind, signal) for i, (kind, signal) in enumerate(kinds)]
    nodes[-1] = (f"n{size - 1}", NodeKind.FINAL, None)
    edges = [(f"n{pick % i}", f"n{i}") for i, pick in enumerate(picks) if i]  # from an earlier node
    if finishing:  # and to a later one
        edges += [(f"n{i}", f"n{i + 1 + pick % (size - 1 - i)}") for i, pick in enumerate(picks[:-1])]
    return _activity(nodes, edges + [(f"n{a}", f"n{b}") for a, b in extra])


@settings(max_examples=300, deadline=None)
@given(ordered)
def test_a_model_in_flow_order_finds_what_the_walks_find(shape):
    activity = _ordered_activity(*shape)
    found = [(d.code, d.element, d.location.line) for d in check_reachability(activity)]
    assert found == _expected(activity)


def test_the_flow_order_shortcut_is_taken_and_refused_where_it_should_be():
    chain = _ordered_activity([(NodeKind.ACTION, None)] * 4, [0, 0, 1, 2], [], True)
    roots, finals = [chain.index_of["n0"]], [chain.index_of["n3"]]
    assert wellformed.in_flow_order(chain, roots, finals) == (True, True)
    looped = _activity(
        [
            ("s", NodeKind.INITIAL, None),
            ("b", NodeKind.ACTION, None),
            ("a", NodeKind.ACTION, None),
            ("e", NodeKind.FINAL, None),
        ],
        [("s", "a"), ("a", "b"), ("b", "e")],
    )  # fmt: skip  (b is fed by a later node: the walk decides)
    assert wellformed.in_flow_order(looped, [0], [3]) == (False, False)
    assert list(check_reachability(looped)) == []
