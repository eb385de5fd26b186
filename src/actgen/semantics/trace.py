"""What a run produces: timed events, stuck tokens, and the result record with its JSON form.

Paths name where something ran: the root activity, then one segment per nested execution (the
callee's name, with ``#n`` from its second execution inside the same caller execution on), then
the node id: ``assembly/pick_localized#2/pick/move_lin#2/move``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import Enum
from json.encoder import encode_basestring_ascii
from math import isfinite
from typing import Any


class Status(str, Enum):
    COMPLETED = "completed"
    DEADLOCK = "deadlock"
    IMPROPER_COMPLETION = "improper_completion"
    FAILED = "failed"


class EventKind(str, Enum):
    ACTION = "action"
    CALL = "call"
    SEND = "send"
    ACCEPT = "accept"


@dataclass(slots=True)
class Event:
    """One execution of an action, call, send or accept node. A call's ``path`` is the path of the
    nested execution it ran (the prefix of every event inside it); ``after`` is the index of the
    event whose end let this one start (token or lane), for the critical path."""

    start: float
    end: float
    lane: str | None
    node: str
    path: str
    activity: str
    kind: EventKind
    label: str
    op: str | None = None
    depth: int = 0
    after: int | None = None
    cancelled: bool = False
    outputs: dict[str, Any] | None = None  # a call's: the callee's outputs when it ended

    @property
    def duration(self) -> float:
        return self.end - self.start

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "start": self.start,
            "end": self.end,
            "lane": self.lane,
            "node": self.node,
            "path": self.path,
            "kind": self.kind.value,
        }
        if self.cancelled:
            data["cancelled"] = True
        return data


@dataclass(frozen=True, slots=True)
class StuckToken:
    """Where a run left something behind: a token on an edge, a waiting node, a lost signal."""

    path: str
    node: str
    lane: str | None
    edge: str | None
    reason: str

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "node": self.node, "lane": self.lane, "edge": self.edge, "reason": self.reason}

    def format(self) -> str:
        lane = f" (lane {self.lane})" if self.lane else ""
        edge = f" on edge {self.edge}" if self.edge else ""
        return f"{self.path}{lane}{edge}: {self.reason}"


@dataclass
class ExecutionResult:
    activity: str
    status: Status
    makespan: float
    events: list[Event] = field(default_factory=list)
    executions: dict[str, int] = field(default_factory=dict)
    outputs: dict[str, Any] = field(default_factory=dict)
    stuck: list[StuckToken] = field(default_factory=list)
    critical_path: list[str] = field(default_factory=list)
    message: str = ""
    steps: int = 0
    critical_events: list[int] = field(default_factory=list)  # indices into events, same chain
    console: list[str] = field(default_factory=list)  # lines fUML WriteLine wrote, in order

    @property
    def ok(self) -> bool:
        return self.status is Status.COMPLETED

    def actions(self) -> list[Event]:
        return [e for e in self.events if e.kind is EventKind.ACTION]

    def to_json(self, lazy_events: bool = False) -> dict[str, Any]:
        """The result as JSON data; ``lazy_events``: the events as an iterator of dicts, made as
        the writer takes them (a 100,000-event trace is never held twice)."""
        events = EventStream(self.events)
        return {
            "activity": self.activity,
            "status": self.status.value,
            "makespan": self.makespan,
            "critical_path": list(self.critical_path),
            "events": events if lazy_events else list(events),
            "executions": dict(self.executions),
            "outputs": dict(self.outputs),
            "stuck": [s.to_json() for s in self.stuck],
            "message": self.message,
            "steps": self.steps,
            "console": list(self.console),
        }


class EventStream:
    """The events of a result as ``Event.to_json`` dicts, made as a writer takes them; or, through
    ``encoded``, the same items as JSON text made by the standard library's own C string and
    number encoders, for a writer that takes text (a dict per event, then encoding it, cost four
    times as much). A stream is read one way, once."""

    def __init__(self, events: list[Event]):
        self._events = events
        self._items = (e.to_json() for e in events)

    def __iter__(self) -> EventStream:
        return self

    def __next__(self) -> dict[str, Any]:
        return next(self._items)

    def encoded(self, size: int) -> Iterator[str]:
        """The items as comma-separated JSON text, ``size`` events a piece. A piece whose times
        are all finite floats writes them as their ``repr``, as ``json`` does, without a call."""
        events, text, string = self._events, _string, encode_basestring_ascii
        for start in range(0, len(events), size):
            piece = events[start : start + size]
            if _plain_times(piece):
                yield ",".join(
                    [
                        f'{{"start":{e.start!r},"end":{e.end!r},"lane":{text(e.lane)},"node":{string(e.node)},'
                        f'"path":{string(e.path)},"kind":"{e.kind._value_}"{_CANCELLED if e.cancelled else ""}}}'
                        for e in piece
                    ]
                )
                continue
            yield ",".join(
                [
                    f'{{"start":{_number(e.start)},"end":{_number(e.end)},"lane":{text(e.lane)},"node":{text(e.node)},'
                    f'"path":{text(e.path)},"kind":"{e.kind._value_}"{_CANCELLED if e.cancelled else ""}}}'
                    for e in piece
                ]
            )


_CANCELLED = ',"cancelled":true'
_FLOATS = {float}


def _plain_times(events: list[Event]) -> bool:
    """Whether every start and end is a finite ``float`` (their sum is finite: NaN, an infinity
    or an overflow make it not; the slow path then decides each)."""
    starts, ends = [e.start for e in events], [e.end for e in events]
    return set(map(type, starts)) | set(map(type, ends)) <= _FLOATS and isfinite(sum(starts) + sum(ends))


def _string(value: str | None) -> str:
    return "null" if value is None else encode_basestring_ascii(value)


def _number(value: float) -> str:
    """As ``json.dumps`` writes a number (it allows NaN and the infinities, as the writer does)."""
    if value != value:
        return "NaN"
    if value in (_INFINITY, -_INFINITY):
        return "Infinity" if value > 0 else "-Infinity"
    return float.__repr__(value) if isinstance(value, float) else repr(value)  # a subclass's repr is not JSON


_INFINITY = float("inf")


def critical_chain(events: list[Event]) -> list[int]:
    """Indices of the chain of action events, each starting when the one before it ended, that
    ends last (a node in a loop appears once per firing)."""
    action = EventKind.ACTION  # an enum member lookup per event would double the cost
    last: int | None = None
    last_end = 0.0
    for index, event in enumerate(events):
        if event.kind is action and (last is None or event.end > last_end):
            last, last_end = index, event.end
    chain: list[int] = []
    seen: set[int] = set()
    while last is not None and last not in seen:
        seen.add(last)
        if events[last].kind is EventKind.ACTION:
            chain.append(last)
        last = events[last].after
    chain.reverse()
    return chain


def critical_path(events: list[Event]) -> list[str]:
    """The paths of ``critical_chain``."""
    return [events[i].path for i in critical_chain(events)]
