"""What a state-space search learns, in the terms of the net it searched (before expansion).

Every explorer (the reference ``full``, the fast ``explicit`` one, the stubborn-set search) fills
one ``Facts``; ``actgen.verify.findings`` turns facts into user findings with traces.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from actgen import graphs
from actgen.verify.net import Leaf, Net


@dataclass
class Facts:
    method: str
    states: int = 0
    complete: bool = True
    limit: str = ""  # why the search stopped early
    remark: str = ""  # what a method adds for the user (not a bound)
    deadlocks: list[list[int]] = field(default_factory=list)  # traces, one per stuck marking
    terminals: set[frozenset] = field(default_factory=set)  # every terminal marking, as items
    improper: dict[int, list[int]] = field(default_factory=dict)  # final transition -> trace ending in it
    unsafe: dict[int, list[int]] = field(default_factory=dict)  # place -> trace to two tokens there
    conflicts: dict[tuple[int, int], list[int]] = field(default_factory=dict)  # pair -> trace to both enabled
    fired: dict[int, list[int]] = field(default_factory=dict)  # transition -> trace to a state enabling it
    livelock: list[int] | None = None  # trace into a region the run cannot leave towards an end
    livelock_transitions: set[int] = field(default_factory=set)
    leftover: dict[int, list[int]] = field(default_factory=dict)  # channel -> trace to an end with a signal unread

    MAX_DEADLOCKS = 20

    def stop(self, reason: str) -> None:
        """The search left something out (a bound was hit): nothing that needs a complete search
        may be claimed, and the reason, with what raises the bound, is shown to the user."""
        self.complete = False
        if reason not in self.limit:
            self.limit = f"{self.limit}; {reason}" if self.limit else reason


@dataclass(frozen=True)
class LanePair:
    """Two transitions (maybe one twice) whose actions share a sequential lane."""

    first: int
    second: int
    lane: str
    leaf_first: Leaf
    leaf_second: Leaf
    need: tuple[tuple[int, int], ...]  # pre of both together: place -> tokens


def lane_pairs(net: Net) -> list[LanePair]:
    pairs: list[LanePair] = []
    with_lanes = [i for i, t in enumerate(net.transitions) if t.lanes]
    for a_pos, a in enumerate(with_lanes):
        ta = net.transitions[a]
        for b in with_lanes[a_pos:]:
            tb = net.transitions[b]
            match = next(((la, fa, fb) for la, fa in ta.lanes for lb, fb in tb.lanes if la == lb), None)
            if match is None:
                continue
            need: dict[int, int] = dict(ta.pre)
            for p, w in tb.pre.items():
                need[p] = need.get(p, 0) + w
            pairs.append(LanePair(a, b, match[0], match[1], match[2], tuple(sorted(need.items()))))
    return pairs


def cycling(moves: list[tuple[int, int, int]]) -> set[int]:
    """Of the moves (source, target, transition) between trapped states, the transitions on a
    cycle: what the run repeats forever (not the moves that lead into the trap)."""
    succ: dict[int, list[int]] = {}
    for source, target, _t in moves:
        succ.setdefault(source, []).append(target)
        succ.setdefault(target, [])
    on_cycle = graphs.on_cycles(succ)
    found = {t for source, target, t in moves if source in on_cycle and target in on_cycle}
    return found or {t for _s, _t, t in moves}
