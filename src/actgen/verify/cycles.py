"""The cycles of a net's transition graph, for the guard reading (``actgen.verify.guards``).

Which nodes are on a loop, and whether a decision is on a loop that avoids the nodes writing the
output it tests (then it would test a value the loop never changes). The strongly connected
components are computed once per net; a question about avoiding some nodes looks only inside the
component of the decision (a loop avoiding them lies within it), so a task with many small loops
(each retry of a compiled task tree) costs one small search per loop, not one over the whole net.
"""

from __future__ import annotations

from collections.abc import Iterable

from actgen import graphs
from actgen.verify.net import Net


class Cycles:
    def __init__(self, net: Net):
        self.net = net
        self.producers = net.producers()
        consumers = net.consumers()
        self.succ = {t: [u for p in tr.post for u in consumers[p]] for t, tr in enumerate(net.transitions)}
        self.component: dict[int, frozenset[int]] = {}
        for component in graphs.strongly_connected(self.succ):
            if len(component) > 1 or any(t in self.succ[t] for t in component):
                frozen = frozenset(component)
                self.component.update((t, frozen) for t in component)
        self.of_node: dict[str, list[int]] = {}
        for t, tr in enumerate(net.transitions):
            self.of_node.setdefault(tr.node or "", []).append(t)

    def cyclic_nodes(self) -> set[str]:
        """Nodes with a transition on a cycle."""
        return {self.net.transitions[t].node or "" for t in self.component}

    def on_cycle_avoiding(self, node: str, avoiding: Iterable[str]) -> bool:
        """``node`` is on a cycle of transitions that belong to none of the ``avoiding`` nodes and
        that can fire again and again without them (``_starved``)."""
        avoiding = set(avoiding)
        for t in self.of_node.get(node, ()):
            component = self.component.get(t)
            if component is None:
                continue
            removed = self._starved(component, avoiding)
            if t in removed:
                continue
            kept = component - removed
            inner = {u: [v for v in self.succ[u] if v in kept] for u in kept}
            if t in graphs.on_cycles(inner):
                return True
        return False

    def _starved(self, component: frozenset[int], avoiding: set[str]) -> set[int]:
        """The component's transitions of the ``avoiding`` nodes, and those that cannot fire again
        and again without them: an input place filled only by those (or by transitions starved in
        turn), so they fire at most as often as tokens were left there. A loop's counter waiting
        for the attempt's outcome is on no cycle that avoids the outcome's writer."""
        transitions = self.net.transitions
        removed = {t for t in component if transitions[t].node in avoiding}

        def gone(u: int) -> bool:
            return u in removed or transitions[u].node in avoiding

        changed = True
        while changed:
            changed = False
            for t in component - removed:
                if any(all(gone(u) for u in self.producers.get(p, ())) for p in transitions[t].pre):
                    removed.add(t)
                    changed = True
        return removed
