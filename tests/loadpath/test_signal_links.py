"""Signal links of the reachability checks when one id sends or accepts several signals: the
id is one node (the last of that id, as ``node_map``), and every signal it sends links it to the
accepts of that signal. One link per signal, the last overwriting the others, made the accept
of the first signal unreachable (found by test_reachability_graph's property test)."""

from __future__ import annotations

from actgen.errors import SourceLocation
from actgen.model.elements import Activity, Edge, Layer, Node, NodeKind
from actgen.model.wellformed import check_reachability


def _activity(nodes, edges) -> Activity:
    return Activity(
        name="a",
        layer=Layer.PRIMITIVE,
        nodes=tuple(
            Node(i, kind, signal=signal, loc=SourceLocation("m.yaml", line))
            for line, (i, kind, signal) in enumerate(nodes, 1)
        ),
        edges=tuple(Edge(s, t) for s, t in edges),
    )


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
