"""The fast explicit search over packed markings (see ``actgen.verify.packed``).

Enabledness is tried only for transitions whose lowest input place is marked. The reachability
graph is kept only when the net has a cycle (an acyclic net cannot livelock), so acyclic models
cost one dict entry per state. Counts are exact up to the token bound; a marking beyond it is
still checked (unsafe places, improper finals, lane conflicts, deadlock) but not expanded, and the
search is then incomplete.

The loop in ``explore`` is the hot path and does only what most markings need: a marking that is
crowded (an ordinary place with two tokens), finished or past the bound goes to ``_State.visit``,
and a transition that records something when it fires (its first firing, an activity final, a
reset, an edge of the kept graph) to ``_State.step``. Both keep the discovery order, so the state
numbering and every trace are those of the plain breadth-first search.
"""

from __future__ import annotations

from collections import deque

from actgen.verify.facts import Facts, cycling, lane_pairs
from actgen.verify.net import Net
from actgen.verify.packed import DEFAULT_MAX_TOKENS, Packed, SearchTree, bound_hint, mask, states_hint


def has_cycle(net: Net) -> bool:
    """A directed cycle through places and transitions (a loop in the model)."""
    consumers = net.consumers()
    succ = {t: [u for p in tr.post for u in consumers[p]] for t, tr in enumerate(net.transitions)}
    colour: dict[int, int] = {}
    for root in succ:
        if root in colour:
            continue
        colour[root] = 1
        stack = [(root, iter(succ[root]))]
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                colour[node] = 2
                stack.pop()
            elif colour.get(nxt) == 1:
                return True
            elif nxt not in colour:
                colour[nxt] = 1
                stack.append((nxt, iter(succ[nxt])))
    return False


class _State:
    """The per-net tables of one explicit search and what it records about each marking."""

    def __init__(self, net: Net, max_tokens: int, max_states: int):
        k = self.k = Packed(net, max_tokens)
        self.facts = Facts("explicit")
        self.tree = SearchTree(k.start)
        self.max_states = max_states
        self.graph = has_cycle(net)
        self.edges: list[tuple[int, int, int]] = []
        # Transitions by the bit length of their lowest input place's bit (a small int: hashing the
        # bit itself would read the whole wide integer): (t, other inputs, add - sub, slow). ``slow``
        # sends the firing to ``step``; a plain transition turns fast once its first firing is recorded.
        self.by_place: dict[int, list[tuple[int, int, int, bool]]] = {}
        self.slot: dict[int, int] = {}  # transition -> its key in ``by_place``
        self.guarded: list[tuple[int, int, int]] = []
        for t, tr in enumerate(net.transitions):
            if tr.inhibit or not tr.pre:
                self.guarded.append((t, k.need[t], k.inhibit[t]))
            else:
                head = self.slot[t] = k.bits * min(tr.pre) + 1
                rest = k.need[t] ^ (1 << (head - 1))
                self.by_place.setdefault(head, []).append((t, rest, k.add[t] - k.sub[t], True))
        # marked places no transition is keyed on (the other inputs of a join) are skipped at once
        self.heads = mask({min(net.transitions[t].pre) for t in self.slot}, 1, k.bits)
        self.plain = [
            t in self.slot and k.keep[t] < 0 and not k.scope[t] and not self.graph for t in range(len(net.transitions))
        ]
        self.odd = k.many | k.done | k.bound  # markings for ``visit``
        # Elsewhere only a channel may hold two tokens: without one, each field is 0 or 1 and the
        # marking is its own mask of marked places.
        self.spread = k.channel_any & ~k.low
        lanes: dict[str, list] = {}
        for pair in lane_pairs(net):
            single = all(w == 1 for _, w in pair.need)
            lanes.setdefault(pair.lane, []).append((pair, mask((p for p, _ in pair.need), 1, k.bits), single))
        # per lane: the input places of its actions (two of them marked, or one crowded, can overlap)
        places = [{p for pair, _, _ in group for p, _ in pair.need} for group in lanes.values()]
        self.groups = [(mask(ps, 1, k.bits), group) for ps, group in zip(places, lanes.values())]
        self.lane_masks = [lane_mask for lane_mask, _ in self.groups]
        self.touched = _touched(net, places, self.lane_masks)
        self.terminal_ids: list[int] = []
        self.fired = bytearray(len(net.transitions))

    def enabled(self, nz: int) -> list[int]:
        found = []
        y = nz & self.heads
        while y:
            bit = y & -y
            y ^= bit
            for t, rest, _delta, _slow in self.by_place[bit.bit_length()]:
                if not rest or nz & rest == rest:
                    found.append(t)
        if self.guarded:
            found += [t for t, need, inhibit in self.guarded if nz & need == need and not nz & inhibit]
        return found

    def visit(self, m: int, position: int) -> None:
        """A crowded or finished marking, or one past the bound: every check, in full."""
        k, facts = self.k, self.facts
        nz = k.nonempty(m)
        crowded = m & k.many
        if crowded:
            self.unsafe(m, position)
        enabled = self.enabled(nz) if not m & k.done else []
        if self.groups:
            self.conflicts(m, nz, crowded, enabled, position)
        if not enabled:
            self.end(m, position)
        expand = not m & k.bound
        if not expand and enabled:
            facts.stop(bound_hint(k.tokens))
        for t in enabled:
            self.step(m, t, position, expand)

    def step(self, m: int, t: int, position: int, expand: bool = True) -> None:
        """Fire ``t`` at marking ``m``, recording what its firing shows."""
        facts, k = self.facts, self.k
        if not self.fired[t]:
            self.fired[t] = 1
            facts.fired[t] = self.tree.trace(position)
            if self.plain[t]:  # nothing more to record: fire it in the loop from now on
                entries = self.by_place[self.slot[t]]
                entries[:] = [(u, need, delta, slow and u != t) for u, need, delta, slow in entries]
        scope = k.scope[t]
        if scope and (m - k.sub[t]) & scope and t not in facts.improper:
            facts.improper[t] = self.tree.trace(position) + [t]
        if not expand:
            return
        m2 = k.fire(m, t)
        index = self.tree.index
        if m2 not in index:
            if len(self.tree.states) >= self.max_states:
                facts.stop(states_hint(self.max_states))
                return
            self.tree.add(m2, position, t)
        if self.graph:
            self.edges.append((position, index[m2], t))

    def unsafe(self, m: int, position: int) -> None:
        for p, c in self.k.decode(m & self.k.ordinary_any).items():
            if c >= 2 and p not in self.facts.unsafe:
                self.facts.unsafe[p] = self.tree.trace(position)

    def conflicts(self, m: int, nz: int, crowded: int, enabled: list[int], position: int) -> None:
        enabled_set: set[int] | None = None
        for lane_mask, group in self.groups:
            y = nz & lane_mask
            if y & (y - 1) or crowded:
                enabled_set = enabled_set if enabled_set is not None else set(enabled)
                _conflicts(self.facts, group, enabled_set, nz, crowded, m, self.k, lambda: self.tree.trace(position))

    def end(self, m: int, position: int) -> None:
        """A marking with no successor: the activity finished, or a deadlock."""
        self.terminal_ids.append(position)
        facts, k = self.facts, self.k
        if m & k.ordinary_any and not m & k.done:
            facts.terminals.add(frozenset(k.decode(m).items()))
            if len(facts.deadlocks) < Facts.MAX_DEADLOCKS:
                facts.deadlocks.append(self.tree.trace(position))
        else:
            _end(facts, m, k, self.tree.trace(position))


def explore(net: Net, max_states: int = 1_000_000, max_tokens: int = DEFAULT_MAX_TOKENS) -> Facts:
    s = _State(net, max_tokens, max_states)
    facts, tree, by_place, guarded = s.facts, s.tree, s.by_place, s.guarded
    states, index, parent, via = tree.states, tree.index, tree.parent, tree.via
    odd, spread, heads, nonempty = s.odd, s.spread, s.heads, s.k.nonempty
    lane_masks, touched = s.lane_masks, s.touched
    for position, m in enumerate(states):  # breadth first: the list grows while it is read
        if m & odd:
            s.visit(m, position)
            continue
        nz = nonempty(m) if m & spread else m
        if lane_masks:
            t = via[position]
            for lane_mask in touched[t] if t >= 0 else lane_masks:
                y = nz & lane_mask
                if y & (y - 1):  # two marked input places in one lane
                    s.conflicts(m, nz, 0, s.enabled(nz), position)
                    break
        moved = False
        y = nz & heads
        while y:
            bit = y & -y
            y ^= bit
            for t, rest, delta, slow in by_place[bit.bit_length()]:
                if not rest or nz & rest == rest:
                    moved = True
                    if slow:
                        s.step(m, t, position)
                        continue
                    m2 = m + delta
                    if m2 not in index:
                        if len(states) < max_states:
                            index[m2] = None  # type: ignore[assignment]  # acyclic: no edge reads it
                            states.append(m2)
                            parent.append(position)
                            via.append(t)
                        else:
                            facts.stop(states_hint(max_states))
        if guarded:
            for t, need, inhibit in guarded:
                if nz & need == need and not nz & inhibit:
                    moved = True
                    s.step(m, t, position)
        if not moved:
            s.end(m, position)
    facts.states = len(states)
    if s.graph and facts.complete:
        _livelock(facts, len(states), s.edges, s.terminal_ids, tree.trace)
    return facts


def _touched(net: Net, places: list[set[int]], lane_masks: list[int]) -> list[list[int]]:
    """Per transition, the lanes a search must check for a conflict after it fired: those it put a
    token into. A pair of a lane's actions enabled after a firing that put none there was enabled
    before it, in the marking it was fired from, which the breadth-first search checked first. Not
    so if an action waits for places to be empty (an inhibitor): then every lane, every time."""
    if any(net.transitions[t].inhibit for pair in lane_pairs(net) for t in (pair.first, pair.second)):
        return [lane_masks] * len(net.transitions)
    lanes_of: dict[int, set[int]] = {}  # place -> the lanes it is an input place of
    for g, ps in enumerate(places):
        for p in ps:
            lanes_of.setdefault(p, set()).add(g)
    return [
        [lane_masks[g] for g in sorted({g for p in tr.post for g in lanes_of.get(p, ())})] for tr in net.transitions
    ]


def _conflicts(facts: Facts, pairs, enabled: set[int], nz: int, crowded: int, m: int, k: Packed, steps) -> None:
    for pair, need, single in pairs:
        key = (pair.first, pair.second)
        if key in facts.conflicts or nz & need != need or pair.first not in enabled or pair.second not in enabled:
            continue
        if single:
            facts.conflicts[key] = steps()
        elif crowded:
            counts = k.decode(m)
            if all(counts.get(p, 0) >= w for p, w in pair.need):
                facts.conflicts[key] = steps()


def _end(facts: Facts, m: int, k: Packed, steps: list[int]) -> None:
    facts.terminals.add(frozenset(k.decode(m).items()))
    if m & k.channel_any:
        for p in k.decode(m & k.channel_any):
            facts.leftover.setdefault(p, steps)


def _livelock(facts: Facts, count: int, edges: list[tuple[int, int, int]], terminal_ids: list[int], trace) -> None:
    reverse: list[list[int]] = [[] for _ in range(count)]
    for source, target, _t in edges:
        reverse[target].append(source)
    can_end = bytearray(count)
    for s in terminal_ids:
        can_end[s] = 1
    queue = deque(terminal_ids)
    while queue:
        for source in reverse[queue.popleft()]:
            if not can_end[source]:
                can_end[source] = 1
                queue.append(source)
    trapped = [s for s in range(count) if not can_end[s]]
    if trapped:
        facts.livelock = trace(trapped[0])
        trapped_set = set(trapped)
        facts.livelock_transitions = cycling([e for e in edges if e[0] in trapped_set])
