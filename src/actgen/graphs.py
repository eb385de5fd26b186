"""Graph searches the packages share, by hand on plain dicts: one depth-first search for back
edges (the code generator's loops and the diagram's upward edges come from the same walk), a
breadth-first reach, and strongly connected components. The model graphs are small; importing
networkx for them cost ``actgen validate`` of one file a quarter of its time (issue 21). The
searches visit nodes and edges in the order networkx does, so results did not change."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Iterable, Mapping

Adjacency = Mapping[Hashable, Iterable[Hashable]]  # node -> its successors, in edge order
_ROOT = object()  # the search root joined to every start node (never a model node)


def adjacency(nodes: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]]) -> dict[Hashable, list[Hashable]]:
    """Successor lists in first-seen edge order, each pair once (a directed graph's adjacency);
    edges with an end outside ``nodes`` are ignored."""
    succ: dict[Hashable, dict[Hashable, None]] = {n: {} for n in nodes}
    for source, target in edges:
        if source in succ and target in succ:
            succ[source][target] = None
    return {n: list(targets) for n, targets in succ.items()}


def back_edges(
    nodes: Iterable[Hashable], starts: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]]
) -> set[tuple[Hashable, Hashable]]:
    """The (source, target) pairs closing a cycle in one depth-first search that visits ``starts``
    in their order (a labelled DFS from a root joined to them): a non-tree edge into a node still
    on the search path. Edges with an end outside ``nodes`` are ignored."""
    succ: dict[Hashable, list[Hashable]] = adjacency(nodes, edges)
    succ[_ROOT] = [s for s in dict.fromkeys(starts) if s in succ]
    visited, on_path = {_ROOT}, {_ROOT}
    back: set[tuple[Hashable, Hashable]] = set()
    stack = [(_ROOT, iter(succ[_ROOT]))]
    while stack:
        parent, children = stack[-1]
        child = next(children, _ROOT)
        if child is _ROOT:  # parent's successors are done
            stack.pop()
            on_path.discard(parent)
        elif child not in visited:
            visited.add(child)
            on_path.add(child)
            stack.append((child, iter(succ[child])))
        elif child in on_path:
            back.add((parent, child))
    return back


def reach_order(
    succ: Adjacency, start: Hashable, follow: Callable[[Hashable], bool] = lambda _n: True
) -> list[Hashable]:
    """``start`` and the nodes it reaches, breadth first in edge order; the successors of a node
    for which ``follow`` is false are not taken (the node itself is reached)."""
    order, seen, queue = [start], {start}, deque([start])
    while queue:
        node = queue.popleft()
        if not follow(node):
            continue
        for target in succ.get(node, ()):
            if target not in seen:
                seen.add(target)
                order.append(target)
                queue.append(target)
    return order


def strongly_connected(succ: Adjacency) -> list[set[Hashable]]:
    """The strongly connected components of the graph (Tarjan's algorithm, without recursion, so
    a 100,000-node chain does not hit the recursion limit). Successors outside ``succ`` are ignored."""
    index: dict[Hashable, int] = {}
    low: dict[Hashable, int] = {}
    stack: list[Hashable] = []
    on_stack: set[Hashable] = set()
    components: list[set[Hashable]] = []
    for root in succ:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        work = [(root, iter(succ[root]))]
        while work:
            node, children = work[-1]
            child = next((c for c in children if c in succ), _ROOT)
            if child is _ROOT:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.add(member)
                        if member == node:
                            break
                    components.append(component)
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(succ[child])))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return components


def on_cycles(succ: Adjacency) -> set[Hashable]:
    """The nodes on some cycle: in a component of several nodes, or with an edge to themselves."""
    cyclic: set[Hashable] = set()
    for component in strongly_connected(succ):
        if len(component) > 1 or any(n in succ[n] for n in component):
            cyclic |= component
    return cyclic
