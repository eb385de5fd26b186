"""The arity checks count edges by the position of the node each end names
(``Activity.edge_ends``); on random activities (ids repeated, edges to $parameters and unknown
ids) they find exactly what counting edges by id gives, in node order."""

from __future__ import annotations

from collections import Counter

from hypothesis import given, settings
from hypothesis import strategies as st

from actgen.errors import SourceLocation
from actgen.model.elements import Activity, Edge, Layer, Node, NodeKind
from actgen.model.wellformed import check_arity

IDS = [f"n{k}" for k in range(5)]
ENDS = [*IDS, "$p", "ghost"]
KINDS = [NodeKind.INITIAL, NodeKind.FINAL, NodeKind.FLOW_FINAL, NodeKind.FORK, NodeKind.JOIN, NodeKind.ACTION]

activities = st.tuples(
    st.lists(st.tuples(st.sampled_from(IDS), st.sampled_from(KINDS)), min_size=1, max_size=8),
    st.lists(st.tuples(st.sampled_from(ENDS), st.sampled_from(ENDS)), max_size=14),
)


def _expected(activity: Activity) -> list[tuple[str, str, int | None]]:
    """The findings by the definition: edges counted by the id at each end."""
    out = Counter(e.source for e in activity.edges)
    into = Counter(e.target for e in activity.edges)
    found = []
    for n in activity.nodes:
        if n.kind is NodeKind.FORK and out[n.id] < 2:
            found.append(("fork-arity", n.id, n.loc.line))
        elif n.kind is NodeKind.JOIN and into[n.id] < 2:
            found.append(("join-arity", n.id, n.loc.line))
        elif n.kind is NodeKind.INITIAL and into[n.id]:
            found.append(("initial-incoming", n.id, n.loc.line))
        elif n.kind in (NodeKind.FINAL, NodeKind.FLOW_FINAL) and out[n.id]:
            found.append(("final-outgoing", n.id, n.loc.line))
    return found


@settings(max_examples=300, deadline=None)
@given(activities)
def test_arity_counts_what_counting_by_id_gives(shape):
    nodes, edges = shape
    activity = Activity(
        name="a",
        layer=Layer.PRIMITIVE,
        nodes=tuple(Node(i, kind, loc=SourceLocation("m.yaml", line)) for line, (i, kind) in enumerate(nodes, 1)),
        edges=tuple(Edge(s, t) for s, t in edges),
    )
    assert [(d.code, d.element, d.location.line) for d in check_arity(activity)] == _expected(activity)
