"""Facts of a search (over a possibly reduced net) turned into findings about model elements.

Every trace is expanded to original firings and replayed on the unreduced net, so a finding's
trace is checked to be a real run of the model and its elements are read off the real marking.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from actgen.verify.facts import Facts, lane_pairs
from actgen.verify.net import CHANNEL, STUCK, Net, NodeInfo

DEADLOCK = "deadlock"
NO_BRANCH = "no_branch"
LIVELOCK = "livelock"
IMPROPER = "improper_completion"
UNSAFE = "unsafe"
DEAD_NODE = "dead_node"
LANE_CONFLICT = "lane_conflict"
UNMATCHED = "unmatched_signal"
ZONE_CONFLICT = "zone_conflict"  # two robots in one workspace zone at once (actgen.verify.zones)
ZONE_GAP = "zone_gap"  # two robots' links can meet where they share no zone (actgen.multirobot.meeting)
SHRINK_LIMIT = 150  # longer traces are reported as found
KINDS = (DEADLOCK, NO_BRANCH, LIVELOCK, IMPROPER, UNSAFE, LANE_CONFLICT, UNMATCHED, DEAD_NODE)
ZONE_KINDS = (
    ZONE_CONFLICT,
    ZONE_GAP,
    DEADLOCK,
)  # what the zone check of a multi-robot task reports (actgen.verify.zones)


@dataclass
class Finding:
    kind: str
    message: str
    elements: list[str]
    lane: str | None = None
    file: str = ""
    line: int | None = None
    trace: list[str] = field(default_factory=list)
    call_path: str = ""
    locations: list[dict] = field(default_factory=list)  # every element with its file:line
    witness: dict | None = None  # data-aware guards: the inputs (and outputs) that reach it

    def to_json(self) -> dict:
        data = {
            "kind": self.kind,
            "message": self.message,
            "elements": self.elements,
            "lane": self.lane,
            "file": self.file,
            "line": self.line,
            "trace": self.trace,
            "call_path": self.call_path,
            "locations": self.locations,
        }
        if self.witness is not None:
            data["witness"] = self.witness
        return data


class _Reporter:
    def __init__(self, base: Net, kernel: Net, facts: Facts):
        self.base, self.kernel, self.facts = base, kernel, facts
        self.findings: list[Finding] = []

    # --- helpers -----------------------------------------------------------------------------

    def expand(self, steps: Iterable[int]) -> list[int]:
        return [t for k in steps for t in self.kernel.transitions[k].tree.linear()]  # type: ignore[union-attr]

    def replay(self, steps: list[int]) -> dict[int, int]:
        marking = dict(self.base.initial)
        for t in steps:
            self.base.fire_in_place(marking, t)
        return marking

    def enabled(self, marking: dict[int, int], t: int, times: int = 1) -> bool:
        tr = self.base.transitions[t]
        return all(marking.get(p, 0) >= w * times for p, w in tr.pre.items()) and not any(
            marking.get(p) for p in tr.inhibit
        )

    def until(self, steps: list[int], holds) -> list[int]:
        """The shortest prefix of ``steps`` after which ``holds`` is true (one replay, linear): a
        reduced net's step fires whole blocks, e.g. every lane of a fork, where two suffice."""
        marking = dict(self.base.initial)
        if holds(marking):
            return []
        for position, t in enumerate(steps):
            self.base.fire_in_place(marking, t)
            if holds(marking):
                return steps[: position + 1]
        return steps

    def shrink(self, steps: list[int], holds) -> list[int]:
        """Drop firings the finding does not need (a reduced net's trace moves whole blocks)."""
        if self.kernel is self.base or len(steps) > SHRINK_LIMIT:
            return steps  # breadth-first traces of the unreduced net are already shortest
        position = len(steps) - 1  # backwards: a firing's dependents are tried before it
        while position >= 0:
            candidate = steps[:position] + steps[position + 1 :]
            marking: dict[int, int] | None = dict(self.base.initial)
            for t in candidate:
                if not self.enabled(marking, t):  # type: ignore[arg-type]
                    marking = None
                    break
                self.base.fire_in_place(marking, t)  # type: ignore[arg-type]
            if marking is not None and holds(marking):
                steps = candidate
            position -= 1
        return steps

    def labels(self, steps: list[int]) -> list[str]:
        return [self.base.transitions[t].label for t in steps]

    def add(
        self, kind: str, message: str, nodes: list[str], steps: list[int], loc_node: NodeInfo | None = None, **extra
    ) -> None:
        info = loc_node or (self.base.nodes.get(nodes[0]) if nodes else None)
        loc = extra.pop("loc", None) or (info.loc if info else None)
        self.findings.append(
            Finding(
                kind,
                message,
                nodes,
                lane=extra.pop("lane", None) or (info.lane if info else None),
                file=loc.file if loc else "",
                line=loc.line if loc else None,
                trace=self.labels(steps),
                call_path=info.call_path if info else self.base.activity,
                locations=[self.location(element) for element in nodes],
            )
        )

    def location(self, element: str) -> dict:
        info = self.base.nodes.get(element)
        loc = info.loc if info else next((p.loc for p in self.base.places if p.element == element), None)
        return {"element": element, "file": loc.file if loc else "", "line": loc.line if loc else None}

    def disjoint(self, marking: dict[int, int], a: int, b: int) -> bool:
        """Enough tokens for both transitions at once."""
        need = dict(self.base.transitions[a].pre)
        for p, w in self.base.transitions[b].pre.items():
            need[p] = need.get(p, 0) + w
        return all(marking.get(p, 0) >= w for p, w in need.items())

    def missing(self, marking: dict[int, int], node: str) -> list[str]:
        """The incoming edges a stuck node still waits for."""
        wanted: list[str] = []
        for t in self.base.transitions:
            if t.node == node:
                wanted += [
                    self.base.places[p].element
                    for p in t.pre
                    if not marking.get(p) and self.base.places[p].element not in wanted
                ]
        return wanted

    def waiting(self, marking: dict[int, int]) -> list[str]:
        places = self.base.places
        return sorted(
            {
                places[p].target or places[p].element
                for p, c in marking.items()
                if c and places[p].kind != CHANNEL and p != self.base.done
            }
        )

    # --- one function per kind -------------------------------------------------------------------

    def deadlocks(self) -> None:
        seen: set[tuple[str, ...]] = set()
        for steps in sorted(self.facts.deadlocks, key=len):
            full = self.expand(steps)
            marking = self.replay(full)
            stuck = self.waiting(marking)
            if tuple(stuck) in seen:
                continue
            seen.add(tuple(stuck))
            blocked = [
                self.base.places[p].target or "" for p, c in marking.items() if c and self.base.places[p].kind == STUCK
            ]
            if blocked:
                for node in blocked:
                    self.add(
                        NO_BRANCH, f"decision {node}: no branch guard holds and it has no else branch", [node], full
                    )
                continue
            needs = "; ".join(
                f"{node} waits for {' and '.join(self.missing(marking, node)) or 'nothing it can get'}"
                for node in stuck
            )
            self.add(DEADLOCK, f"nothing can move and the activity has not finished: {needs}", stuck, full)

    def improper(self) -> None:
        for _final, steps in sorted(self.facts.improper.items()):
            full = self.expand(steps)
            last = full[-1]
            base_final = self.base.transitions[last]

            def leftover(marking: dict[int, int], final=base_final) -> dict[int, int]:
                return {p: c for p, c in marking.items() if p in final.reset and c > final.pre.get(p, 0)}

            def ready(m: dict[int, int], last=last) -> bool:
                return self.enabled(m, last) and bool(leftover(m))

            full = self.shrink(self.until(full[:-1], ready), ready) + [last]
            left = leftover(self.replay(full[:-1]))
            elsewhere = self.waiting(left)
            node = base_final.node or base_final.label
            self.add(
                IMPROPER,
                f"final node {node} is reached while tokens remain at {', '.join(elsewhere)}",
                [node, *elsewhere],
                full,
            )

    def unsafe(self) -> None:
        reported: set[int] = set()
        for _place, steps in sorted(self.facts.unsafe.items(), key=lambda item: len(item[1])):
            full = self.expand(steps)
            marking = self.replay(full)
            for p, c in sorted(marking.items()):
                place = self.base.places[p]
                if c >= 2 and place.kind != CHANNEL and p not in reported:
                    reported.add(p)
                    full = self.until(full, lambda m, p=p: m.get(p, 0) >= 2)
                    full = self.shrink(full, lambda m, p=p: m.get(p, 0) >= 2)
                    c = self.replay(full)[p]
                    target = self.base.nodes.get(place.target or "")
                    self.add(
                        UNSAFE,
                        f"{c} tokens can sit on {place.element} at once (branches meet without a join)",
                        [place.element],
                        full,
                        target,
                        loc=place.loc,
                    )

    def lane_conflicts(self) -> None:
        seen: set[frozenset[str]] = set()
        witnesses: list[tuple[list[int], int, int, str]] = []
        for pair in lane_pairs(self.kernel):
            steps = self.facts.conflicts.get((pair.first, pair.second))
            if steps is None:
                continue
            first, second = self.kernel.transitions[pair.first], self.kernel.transitions[pair.second]
            full = self.expand(steps) + first.tree.prefix(pair.leaf_first) + second.tree.prefix(pair.leaf_second)  # type: ignore[operator,union-attr]
            witnesses.append((full, pair.leaf_first.transition, pair.leaf_second.transition, pair.lane))
        for k, t in enumerate(self.kernel.transitions):
            if k not in self.facts.fired:
                continue
            for inner in t.conflicts:
                full = (
                    self.expand(self.facts.fired[k])
                    + t.tree.prefix(inner.par)
                    + inner.par.prefix(inner.first)
                    + inner.par.prefix(inner.second)
                )  # type: ignore[operator,union-attr]
                witnesses.append((full, inner.first.transition, inner.second.transition, inner.lane))
        for full, a, b, lane in sorted(witnesses, key=lambda w: len(w[0])):
            na, nb = self.base.transitions[a].node or "", self.base.transitions[b].node or ""
            key = frozenset((na, nb))
            if key in seen:
                continue
            seen.add(key)
            if a == b:
                full = self.shrink(full, lambda m, a=a: self.enabled(m, a, 2))
            else:
                full = self.shrink(
                    full, lambda m, a=a, b=b: self.enabled(m, a) and self.enabled(m, b) and self.disjoint(m, a, b)
                )
            what = f"{na} can run twice at once" if na == nb else f"{na} and {nb} can run at the same time"
            self.add(
                LANE_CONFLICT, f"lane {lane} is sequential, but {what}", [na, nb] if na != nb else [na], full, lane=lane
            )

    def dead_nodes(self) -> None:
        if not self.facts.complete:
            return
        fired = {leaf.transition for k in self.facts.fired for leaf in self.kernel.transitions[k].tree.leaves()}  # type: ignore[union-attr]
        live_nodes = {self.base.transitions[t].node for t in fired}
        for qid, info in self.base.nodes.items():
            if qid in live_nodes:
                continue
            if info.kind == "accept":
                self.add(UNMATCHED, f"accept {qid} can never receive signal {info.signal!r}", [qid], [])
            else:
                self.add(DEAD_NODE, f"{info.kind} node {qid} is never executed in any run", [qid], [])

    def livelock(self) -> None:
        if self.facts.livelock is None:
            return
        full = self.expand(self.facts.livelock)
        nodes = sorted(
            {
                self.base.transitions[leaf.transition].node or ""
                for k in self.facts.livelock_transitions
                for leaf in self.kernel.transitions[k].tree.leaves()
            }
        )  # type: ignore[union-attr]
        self.add(
            LIVELOCK, f"the run can cycle forever through {', '.join(nodes)} without being able to finish", nodes, full
        )

    def leftover(self) -> None:
        for channel, steps in sorted(self.facts.leftover.items()):
            place = self.base.places[channel]
            signal = place.name.split(":", 1)[1]
            sends = sorted(q for q, info in self.base.nodes.items() if info.kind == "send" and info.signal == signal)
            self.add(
                UNMATCHED, f"signal {signal!r} sent by {', '.join(sends)} is never received", sends, self.expand(steps)
            )


def report(base: Net, kernel: Net, facts: Facts) -> list[Finding]:
    reporter = _Reporter(base, kernel, facts)
    for step in (
        reporter.deadlocks,
        reporter.livelock,
        reporter.improper,
        reporter.unsafe,
        reporter.lane_conflicts,
        reporter.leftover,
        reporter.dead_nodes,
    ):
        step()
    return reporter.findings
