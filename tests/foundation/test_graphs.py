"""``actgen.graphs`` searches by hand what networkx searched before (issue 21: networkx cost
``validate`` a quarter of its start-up): the same back edges, the same breadth-first order and the
same cycles as networkx on random directed graphs, self-loops and parallel edges included."""

from __future__ import annotations

import networkx as nx
from hypothesis import given, settings
from hypothesis import strategies as st

from actgen import graphs

graph_shapes = st.integers(min_value=1, max_value=12).flatmap(
    lambda n: st.tuples(
        st.just(list(range(n))),
        st.lists(st.tuples(st.integers(0, n + 1), st.integers(0, n + 1)), max_size=3 * n),  # n, n+1: outside
        st.lists(st.integers(0, n - 1), min_size=1, max_size=3),
    )
)

_ROOT = object()


def nx_back_edges(nodes, starts, edges):
    """The previous implementation, on networkx's labelled depth-first search."""
    graph = nx.DiGraph()
    graph.add_nodes_from(nodes)
    known = set(graph)
    graph.add_edges_from((_ROOT, s) for s in dict.fromkeys(starts))
    graph.add_edges_from((s, t) for s, t in edges if s in known and t in known)
    on_path, back = set(), set()
    for source, target, kind in nx.dfs_labeled_edges(graph, _ROOT):
        if kind == "forward":
            on_path.add(target)
        elif kind == "reverse":
            on_path.discard(target)
        elif kind == "nontree" and target in on_path:
            back.add((source, target))
    return back


@settings(max_examples=300, deadline=None)
@given(graph_shapes)
def test_back_edges_match_networkx(shape):
    nodes, edges, starts = shape
    assert graphs.back_edges(nodes, starts, edges) == nx_back_edges(nodes, starts, edges)


@settings(max_examples=300, deadline=None)
@given(graph_shapes, st.integers(0, 11))
def test_reach_order_matches_networkx_bfs(shape, stop):
    nodes, edges, starts = shape
    succ = graphs.adjacency(nodes, edges)
    graph = nx.DiGraph()
    graph.add_nodes_from(nodes)
    graph.add_edges_from((s, t) for s, t in edges if s in succ and t in succ)
    cut = nx.subgraph_view(graph, filter_edge=lambda u, _v: u != stop)
    expected = [starts[0], *(t for _s, t in nx.bfs_edges(cut, starts[0]))]
    assert graphs.reach_order(succ, starts[0], lambda n: n != stop) == expected


@settings(max_examples=300, deadline=None)
@given(graph_shapes)
def test_components_and_cycles_match_networkx(shape):
    nodes, edges, _starts = shape
    succ = graphs.adjacency(nodes, edges)
    graph = nx.DiGraph()
    graph.add_nodes_from(nodes)
    graph.add_edges_from((s, t) for s, t in edges if s in succ and t in succ)
    found = sorted(sorted(c) for c in graphs.strongly_connected(succ))
    assert found == sorted(sorted(c) for c in nx.strongly_connected_components(graph))
    cyclic = [c for c in nx.strongly_connected_components(graph) if len(c) > 1 or any(graph.has_edge(n, n) for n in c)]
    expected = {n for c in cyclic for n in c}
    assert graphs.on_cycles(succ) == expected


def test_a_long_chain_does_not_recurse():
    """100,000 nodes in one cycle: no recursion limit, one component."""
    n = 100_000
    succ = {i: [(i + 1) % n] for i in range(n)}
    assert graphs.on_cycles(succ) == set(range(n))
    assert graphs.back_edges(range(n), [0], [(i, (i + 1) % n) for i in range(n)]) == {(n - 1, 0)}
