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
        return _row_json(as_row(self))  # one form for an event and a run's row of it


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


Row = tuple  # an event as a run records it: ``Event``'s fields, in order (``EventRows``)


class EventRows:
    """A run's events as it recorded them: one tuple of ``Event``'s thirteen fields per event, in
    field order (a tuple costs a sixth of an ``Event`` to make). ``ExecutionResult.events`` turns
    them into ``Event`` objects when first read; ``to_json`` writes them without."""

    __slots__ = ("rows",)

    def __init__(self, rows: list[Row]):
        self.rows = rows

    def __len__(self) -> int:
        return len(self.rows)

    def events(self) -> list[Event]:
        return [Event(*row) for row in self.rows]


def as_row(event: Event) -> Row:
    """An ``Event`` as an ``EventRows`` row."""
    return (event.start, event.end, event.lane, event.node, event.path, event.activity, event.kind, event.label,
            event.op, event.depth, event.after, event.cancelled, event.outputs)  # fmt: skip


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
        events = EventStream(self.__dict__["events"])  # the run's rows, unless already read as events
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


def _events(result: ExecutionResult) -> list[Event]:
    """``ExecutionResult.events``: a run's rows become ``Event`` objects when first read."""
    events = result.__dict__["events"]
    if events.__class__ is EventRows:
        events = result.__dict__["events"] = events.events()
    return events


def _set_events(result: ExecutionResult, events: list[Event] | EventRows) -> None:
    result.__dict__["events"] = events


# After the dataclass is made: its ``__init__`` (and ``replace``) assign ``events`` through this.
_EVENTS = property(_events, _set_events, doc="The run's events, in the order they started.")
ExecutionResult.events = _EVENTS  # type: ignore[assignment]


class EventStream:
    """The events of a result as ``Event.to_json`` dicts, made as a writer takes them; or, through
    ``encoded``, the same items as JSON text made by the standard library's own C string and
    number encoders, for a writer that takes text (a dict per event, then encoding it, cost four
    times as much). A stream is read one way, once."""

    def __init__(self, events: list[Event] | EventRows):
        rows = events.rows if events.__class__ is EventRows else None
        self._rows = rows
        self._events = events
        self._items = (_row_json(r) for r in rows) if rows is not None else (e.to_json() for e in events)

    def __iter__(self) -> EventStream:
        return self

    def __next__(self) -> dict[str, Any]:
        return next(self._items)

    def encoded(self, size: int) -> Iterator[str]:
        """The items as comma-separated JSON text, ``size`` events a piece. A piece whose times
        are all finite floats writes them as their ``repr``, as ``json`` does, without a call."""
        rows, events, text, string = self._rows, self._events, _string, encode_basestring_ascii
        lanes = _Texts()  # a lane's JSON text, made once per lane name (a dict lookup, not a call, per event)
        for start in range(0, len(events), size):
            piece = (
                rows[start : start + size] if rows is not None else [as_row(e) for e in events[start : start + size]]
            )
            if _plain_times(piece):  # row: start, end, lane, node, path, activity, kind, ..., cancelled (11)
                yield ",".join(
                    [
                        f'{{"start":{e[0]!r},"end":{e[1]!r},"lane":{lanes[e[2]]},"node":{string(e[3])},'
                        f'"path":{string(e[4])},"kind":"{e[6]._value_}"{_CANCELLED if e[11] else ""}}}'
                        for e in piece
                    ]
                )
                continue
            yield ",".join(
                [
                    f'{{"start":{_number(e[0])},"end":{_number(e[1])},"lane":{text(e[2])},"node":{text(e[3])},'
                    f'"path":{text(e[4])},"kind":"{e[6]._value_}"{_CANCELLED if e[11] else ""}}}'
                    for e in piece
                ]
            )


def _row_json(row: Row) -> dict[str, Any]:
    """``Event.to_json`` of a row."""
    data: dict[str, Any] = {"start": row[0], "end": row[1], "lane": row[2], "node": row[3], "path": row[4],
                            "kind": row[6].value}  # fmt: skip
    if row[11]:
        data["cancelled"] = True
    return data


_CANCELLED = ',"cancelled":true'
_FLOATS = {float}


def _plain_times(rows: list[Row]) -> bool:
    """Whether every start and end is a finite ``float`` (their sum is finite: NaN, an infinity
    or an overflow make it not; the slow path then decides each)."""
    starts, ends = [r[0] for r in rows], [r[1] for r in rows]
    return set(map(type, starts)) | set(map(type, ends)) <= _FLOATS and isfinite(sum(starts) + sum(ends))


class _Texts(dict):
    """JSON text of strings (or null), each made on first use."""

    def __missing__(self, value: str | None) -> str:
        text = self[value] = _string(value)
        return text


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


def critical_chain(events: list[Event] | list[Row]) -> list[int]:
    """Indices of the chain of action events, each starting when the one before it ended, that
    ends last (a node in a loop appears once per firing). ``events``: events or their rows."""
    rows = [as_row(e) for e in events] if events and events[0].__class__ is not tuple else events
    action = EventKind.ACTION  # an enum member lookup per event would double the cost
    last: int | None = None
    last_end = 0.0
    for index, row in enumerate(rows):  # row: end (1), kind (6), after (10)
        if row[6] is action and (last is None or row[1] > last_end):
            last, last_end = index, row[1]
    chain: list[int] = []
    seen: set[int] = set()
    while last is not None and last not in seen:
        seen.add(last)
        if rows[last][6] is action:
            chain.append(last)
        last = rows[last][10]
    chain.reverse()
    return chain


def critical_path(events: list[Event]) -> list[str]:
    """The paths of ``critical_chain``."""
    return [events[i].path for i in critical_chain(events)]
