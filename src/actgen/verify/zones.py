"""Zones as mutual-exclusion resources: no two robots inside one zone at once, in any interleaving.

The task is read as its branches (``actgen.multirobot.plan``): each robot call occupies, from its
start to its end, the zones ``actgen.multirobot.occupancy`` derives from its poses (or that the
cell declares); sends and accepts are the interlock signals (counted, as fUML signals are). The
search visits every interleaving of the branches breadth-first, so the first state in which two
robots are inside one zone is reached by a shortest trace: that is the ``zone_conflict`` finding
and its counterexample. A zone's ``together`` pairs (the two halves of a handover) may share it.
A state where some branch can never go on again is a ``deadlock`` (each robot waiting for a zone
the other holds, a grant that never comes). The task's own synchronisation (the bound task:
every robot its own lane) is verified by the ordinary verifier beside it (``verify_task_zones``).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from actgen.library import Library
from actgen.multicell import MultiCell
from actgen.multirobot.bind import bind_task
from actgen.multirobot.meeting import Gap, gaps
from actgen.multirobot.occupancy import Occupation, occupations
from actgen.multirobot.plan import Plan, Step, read_plan
from actgen.verify.check import INCONCLUSIVE, SOUND, UNSOUND, Result, verify_activity
from actgen.verify.findings import DEADLOCK, ZONE_CONFLICT, ZONE_GAP, Finding

DEFAULT_MAX_STATES = 2_000_000


@dataclass(frozen=True)
class _Op:
    kind: str  # call | send | accept
    step: Step
    zones: frozenset[str] = frozenset()
    signal: int = -1  # a call standing between calls: -2 before its start, -3 after its end


@dataclass
class ZoneResult:
    """The zone check of one task and, beside it, the ordinary verification of the bound task."""

    task: str
    verdict: str
    findings: list[Finding] = field(default_factory=list)
    states: int = 0
    seconds: float = 0.0
    occupations: list[dict] = field(default_factory=list)
    synchronisation: Result | None = None
    note: str = ""

    @property
    def sound(self) -> bool:
        return self.verdict == SOUND

    def to_json(self) -> dict[str, Any]:
        return {
            "task": self.task,
            "verdict": self.verdict,
            "findings": [f.to_json() for f in self.findings],
            "states": self.states,
            "seconds": round(self.seconds, 6),
            "occupations": self.occupations,
            "synchronisation": self.synchronisation.to_json() if self.synchronisation else None,
            "note": self.note,
        }


class _Search:
    def __init__(self, plan: Plan, found: Mapping[tuple[str, ...], Occupation], cell: MultiCell, robots: set[str]):
        signals = sorted({s.signal for b in plan.branches for s in b.steps if s.signal})
        index = {name: i for i, name in enumerate(signals)}
        self.signals = signals
        self.lanes = [b.lane for b in plan.branches]
        self.robot = [b.lane in robots for b in plan.branches]
        self.ops = [
            [
                _Op(s.kind, s, found[s.path].zones if s.path in found else frozenset(), index.get(s.signal, -1))
                for s in b.steps
            ]
            for b in plan.branches
        ]
        self.together = {z.name: {frozenset(pair) for pair in z.together} for z in cell.zones}
        self.standing = [_standing(ops, found) for ops in self.ops]

    def conflict(self, state: tuple[int, ...]) -> tuple[str, int, int, _Op, _Op] | None:
        """Two robots in one zone: each inside a call (the zones it sweeps) or standing between
        calls (the zones its last posture is in, until its next call moves it)."""
        inside = [
            (i, self.ops[i][p // 2] if p % 2 else self.standing[i][p // 2])
            for i, p in enumerate(state[: len(self.ops)])
            if self.robot[i]
        ]
        for a in range(len(inside)):
            for b in range(a + 1, len(inside)):
                (i, x), (j, y) = inside[a], inside[b]
                for zone in sorted(x.zones & y.zones):
                    if frozenset((x.step.group, y.step.group)) not in self.together.get(zone, set()):
                        return zone, i, j, x, y
        return None

    def moves(self, state: tuple[int, ...]) -> list[tuple[tuple[int, ...], str]]:
        n, result = len(self.ops), []
        for i, p in enumerate(state[:n]):
            if p // 2 >= len(self.ops[i]):
                continue
            op = self.ops[i][p // 2]
            lane, label = self.lanes[i], op.step.label
            if op.kind == "call":
                text = (
                    f"{lane}: {label} ends"
                    if p % 2
                    else f"{lane}: {label} starts ({op.step.behavior}{_zones(op.zones)})"
                )
                result.append((state[:i] + (p + 1,) + state[i + 1 :], text))
            elif op.kind == "send":
                counts = state[n : n + op.signal] + (state[n + op.signal] + 1,) + state[n + op.signal + 1 :]
                result.append(
                    (state[:i] + (p + 2,) + state[i + 1 : n] + counts, f"{lane}: {label} sends {op.step.signal}")
                )
            elif state[n + op.signal] > 0:
                counts = state[n : n + op.signal] + (state[n + op.signal] - 1,) + state[n + op.signal + 1 :]
                result.append(
                    (state[:i] + (p + 2,) + state[i + 1 : n] + counts, f"{lane}: {label} accepts {op.step.signal}")
                )
        return result

    def finished(self, state: tuple[int, ...]) -> bool:
        return all(p // 2 >= len(ops) for p, ops in zip(state, self.ops, strict=False))


def _standing(ops: list[_Op], found: Mapping[tuple[str, ...], Occupation]) -> list[_Op]:
    """Per position of a branch (and one past its end), where the robot stands between calls: the
    zones the last call's end posture is in (before any call: where the first one starts)."""
    calls = [op for op in ops if op.kind == "call" and op.step.path in found]
    here = found[calls[0].step.path] if calls else None
    current = _Op("call", here.step, here.before, -2) if here else _Op("call", Step("call", ("home",), ""))
    out = []
    for op in [*ops, None]:
        out.append(current)
        if op is not None and op.kind == "call" and op.step.path in found:
            current = _Op("call", op.step, found[op.step.path].rests, -3)
    return out


def _zones(zones: frozenset[str]) -> str:
    return f"; in {', '.join(sorted(zones))}" if zones else ""


def _trace(parent: dict, state: tuple[int, ...]) -> list[str]:
    lines = []
    while parent[state] is not None:
        state, text = parent[state]
        lines.append(text)
    return lines[::-1]


def _explore(search: _Search, max_states: int) -> tuple[list[Finding], int, bool]:
    start = tuple([0] * len(search.ops) + [0] * len(search.signals))
    parent: dict[tuple[int, ...], Any] = {start: None}
    queue, findings, seen_zones, deadlocked = deque([start]), [], set(), False
    while queue:
        state = queue.popleft()
        hit = search.conflict(state)
        if hit is not None and hit[0] not in seen_zones:
            seen_zones.add(hit[0])
            findings.append(_conflict_finding(search, state, hit, _trace(parent, state)))
        moves = search.moves(state)
        if not moves and not search.finished(state) and not deadlocked:
            deadlocked = True
            findings.append(_deadlock_finding(search, state, _trace(parent, state)))
        for successor, text in moves:
            if successor not in parent:
                if len(parent) >= max_states:
                    return findings, len(parent), False
                parent[successor] = (state, text)
                queue.append(successor)
    return findings, len(parent), True


def _location(step: Step) -> dict:
    return {"element": step.label, "file": step.file, "line": step.line}


def _conflict_finding(search: _Search, state: tuple[int, ...], hit: tuple, trace: list[str]) -> Finding:
    zone, i, j, x, y = hit
    first, second = x.step, y.step
    how = [{-2: ", standing before it", -3: ", standing after it"}.get(op.signal, "") for op in (x, y)]
    message = (
        f"zone {zone}: {search.lanes[i]} ({first.label}, {first.behavior}{how[0]}) and {search.lanes[j]} "
        f"({second.label}, {second.behavior}{how[1]}) are inside it at once"
    )
    return Finding(
        ZONE_CONFLICT,
        message,
        [first.label, second.label],
        lane=search.lanes[j],
        file=second.file,
        line=second.line,
        trace=trace,
        locations=[_location(first), _location(second)],
    )


def _deadlock_finding(search: _Search, state: tuple[int, ...], trace: list[str]) -> Finding:
    waiting = [
        (search.lanes[i], search.ops[i][p // 2].step)
        for i, p in enumerate(state[: len(search.ops)])
        if p // 2 < len(search.ops[i])
    ]
    what = "; ".join(f"{lane} waits at {step.label} for {step.signal}" for lane, step in waiting)
    first = waiting[0][1]
    return Finding(
        DEADLOCK,
        f"no branch can go on: {what}",
        [s.label for _, s in waiting],
        lane=waiting[0][0],
        file=first.file,
        line=first.line,
        trace=trace,
        locations=[_location(s) for _, s in waiting],
    )


def _gap_finding(gap: Gap) -> Finding:
    """Two phases whose links can meet with no zone between them: the zone check cannot separate them."""
    first, second = gap.first.occupation.step, gap.second.occupation.step
    x, y, z = (round(v, 3) for v in gap.point)
    message = (
        f"{gap.first.text} and {gap.second.text} can touch near [{x}, {y}, {z}] (cell frame; the grown "
        f"capsules overlap {gap.depth * 1000:.0f} mm) but share no zone: no interlock keeps them apart "
        "(draw a zone there, or declare one in zones[].skills)"
    )
    return Finding(
        ZONE_GAP,
        message,
        [first.label, second.label],
        lane=second.lane,
        file=second.file,
        line=second.line,
        locations=[_location(first), _location(second)],
    )


def check_zones(
    library: Library,
    task: str,
    cell: MultiCell,
    inputs: Mapping[str, Any] | None = None,
    max_states: int = DEFAULT_MAX_STATES,
) -> ZoneResult:
    """The zone check alone (the unbound library: skills on the role lane)."""
    started = time.perf_counter()
    plan = read_plan(library, task, inputs)
    found = occupations(library, plan, cell)
    search = _Search(plan, found, cell, set(cell.lanes))
    findings, states, complete = _explore(search, max_states)
    findings += [_gap_finding(gap) for gap in gaps(found, cell)]
    verdict = UNSOUND if findings else SOUND if complete else INCONCLUSIVE
    rows = [
        {"step": o.step.label, "lane": o.step.lane, "skill": o.step.behavior, "zones": dict(sorted(o.why.items()))}
        for o in found.values()
    ]
    note = "" if complete else f"stopped after {max_states} states"
    return ZoneResult(task, verdict, findings, states, time.perf_counter() - started, rows, note=note)


def verify_task_zones(
    library: Library,
    task: str,
    cell: MultiCell,
    inputs: Mapping[str, Any] | None = None,
    max_states: int = DEFAULT_MAX_STATES,
) -> ZoneResult:
    """The zone check plus the ordinary verification of the task with its robot lanes bound."""
    started = time.perf_counter()
    result = check_zones(library, task, cell, inputs, max_states)
    bound = bind_task(library, task, cell.lanes)
    result.synchronisation = verify_activity(bound, task, max_states=max_states)
    sync = result.synchronisation
    known = {(f.kind, tuple(f.elements)) for f in result.findings}
    if not (any(f.kind == DEADLOCK for f in result.findings) and all(f.kind == DEADLOCK for f in sync.findings)):
        result.findings += [f for f in sync.findings if (f.kind, tuple(f.elements)) not in known]
    if result.findings:
        result.verdict = UNSOUND
    elif sync.verdict != SOUND:
        result.verdict = INCONCLUSIVE
    result.seconds = time.perf_counter() - started
    return result
