"""The activity metamodel: immutable records of activities, lanes, nodes and edges.

It knows nothing of files, YAML, XMI or devices; loaders build it, and every element keeps the
source location it came from so that every error and finding can point at it.

The records are frozen dataclasses, not pydantic models: the loaders check every value with its
file and line before building one, so a second validation only cost time (7 us a node, the
largest share of loading 100,000 nodes) and the pydantic import (a third of ``validate`` of one
small file). ``model_copy`` and ``model_fields`` keep the names code written against the
pydantic records uses.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field
from enum import Enum
from functools import cached_property
from operator import attrgetter
from typing import Any, ClassVar

from actgen.errors import SourceLocation
from actgen.model.records import fast_builder

_NOWHERE = SourceLocation()
_ID, _SOURCE, _TARGET = attrgetter("id"), attrgetter("source"), attrgetter("target")

ELSE_GUARD = "else"


class Layer(str, Enum):
    PRIMITIVE = "primitive"
    SKILL = "skill"
    TASK = "task"


class NodeKind(str, Enum):
    INITIAL = "initial"
    FINAL = "final"
    FLOW_FINAL = "flow_final"
    FORK = "fork"
    JOIN = "join"
    DECISION = "decision"
    MERGE = "merge"
    ACTION = "action"
    CALL = "call"
    SEND = "send"
    ACCEPT = "accept"


CONTROL_KINDS = frozenset(
    {
        NodeKind.INITIAL,
        NodeKind.FINAL,
        NodeKind.FLOW_FINAL,
        NodeKind.FORK,
        NodeKind.JOIN,
        NodeKind.DECISION,
        NodeKind.MERGE,
    }
)
EXECUTABLE_KINDS = frozenset({NodeKind.ACTION, NodeKind.CALL, NodeKind.SEND, NodeKind.ACCEPT})
FINAL_KINDS = frozenset({NodeKind.FINAL, NodeKind.FLOW_FINAL})

NOOP_OP = "noop"
VALUE_OP = "value"
# Operations that compute instead of driving a device; allowed in every layer.
PURE_OPS = frozenset({NOOP_OP, VALUE_OP})


class EdgeKind(str, Enum):
    CONTROL = "control"
    OBJECT = "object"


class _Frozen:
    """What the records share: a changed copy, and the names of their fields."""

    __slots__ = ()
    model_fields: ClassVar[dict[str, dataclasses.Field]]

    def model_copy(self, update: dict[str, Any] | None = None, deep: bool = False) -> Any:
        """A copy with ``update`` applied (a new record: cached tables such as ``node_map`` are
        built again for it)."""
        source = copy.deepcopy(self) if deep else self
        return dataclasses.replace(source, **(update or {}))


def _record(cls: type) -> type:
    """A frozen dataclass with ``model_fields``; ``slots`` (and a fast ``build``) unless it caches
    tables."""
    slots = not any(isinstance(v, cached_property) for v in vars(cls).values())
    made = dataclass(frozen=True, slots=slots)(cls)
    made.model_fields = {f.name: f for f in dataclasses.fields(made)}
    if slots:
        made.build = _LazyBuilder()
    return made


class _LazyBuilder:
    """``Record.build``, made by ``fast_builder`` on first use and then kept on the class: making
    it is an ``exec`` per record class, which a command that builds no records (``validate`` from
    the cache) would pay at import."""

    def __get__(self, instance: object, owner: type) -> type:
        builder = fast_builder(owner)
        owner.build = builder  # the class attribute replaces this descriptor
        return builder


def _tuple(value: Any) -> tuple:
    return value if value.__class__ is tuple else tuple(value)


@_record
class Parameter(_Frozen):
    """A start-time input or an output of an activity (the ports on its border in the paper)."""

    name: str
    type: str = "any"
    default: Any = None
    has_default: bool = False
    unit: str | None = None
    range: tuple[float, float] | None = None  # declared [low, high] of a number (the verifier's domain)
    doc: str = ""
    loc: SourceLocation = _NOWHERE

    def __post_init__(self) -> None:
        if self.range is not None and self.range.__class__ is not tuple:
            object.__setattr__(self, "range", tuple(self.range))


@_record
class Pin(_Frozen):
    """An output pin of an action node: a value the device operation produces."""

    name: str
    type: str = "any"
    range: tuple[float, float] | None = None
    loc: SourceLocation = _NOWHERE

    def __post_init__(self) -> None:
        if self.range is not None and self.range.__class__ is not tuple:
            object.__setattr__(self, "range", tuple(self.range))


@_record
class Lane(_Frozen):
    """A swimlane: one lifeline (task controller, robot, vision). Sequential unless concurrent."""

    name: str
    concurrent: bool = False
    doc: str = ""
    loc: SourceLocation = _NOWHERE


@_record
class Node(_Frozen):
    id: str
    kind: NodeKind
    name: str = ""
    lane: str | None = None
    behavior: str | None = None
    op: str | None = None
    args: dict[str, Any] = field(default_factory=dict)
    duration: float | str | None = None
    signal: str | None = None
    outputs: tuple[Pin, ...] = ()
    decision_input: str | None = None
    doc: str = ""
    loc: SourceLocation = _NOWHERE

    def __post_init__(self) -> None:
        if self.kind.__class__ is not NodeKind:
            object.__setattr__(self, "kind", NodeKind(self.kind))
        if self.outputs.__class__ is not tuple:
            object.__setattr__(self, "outputs", tuple(self.outputs))

    @property
    def label(self) -> str:
        return self.name or self.id


@_record
class Edge(_Frozen):
    """A control or object flow. ``source``/``target`` are node ids, or ``$name`` for the
    activity's own parameters (as a source) and outputs (as a target)."""

    source: str
    target: str
    source_pin: str | None = None
    target_pin: str | None = None
    guard: str | None = None
    weight: int = 1
    kind: EdgeKind = EdgeKind.CONTROL
    name: str = ""
    loc: SourceLocation = _NOWHERE

    def __post_init__(self) -> None:
        if self.kind.__class__ is not EdgeKind:
            object.__setattr__(self, "kind", EdgeKind(self.kind))

    @property
    def is_else(self) -> bool:
        return self.guard is not None and self.guard.strip() == ELSE_GUARD

    def describe(self) -> str:
        source = f"{self.source}.{self.source_pin}" if self.source_pin else self.source
        target = f"{self.target}.{self.target_pin}" if self.target_pin else self.target
        return f"{source} -> {target}"


def is_boundary_ref(endpoint: str) -> bool:
    """True for ``$name`` endpoints that mean the activity's own parameter or output."""
    return endpoint.startswith("$")


@_record
class Activity(_Frozen):
    name: str
    layer: Layer
    doc: str = ""
    parameters: tuple[Parameter, ...] = ()
    outputs: tuple[Parameter, ...] = ()
    lanes: tuple[Lane, ...] = ()
    nodes: tuple[Node, ...] = ()
    edges: tuple[Edge, ...] = ()
    loc: SourceLocation = _NOWHERE

    def __post_init__(self) -> None:
        if self.layer.__class__ is not Layer:
            object.__setattr__(self, "layer", Layer(self.layer))
        for name in ("parameters", "outputs", "lanes", "nodes", "edges"):
            value = getattr(self, name)
            if value.__class__ is not tuple:
                object.__setattr__(self, name, tuple(value))

    @cached_property
    def node_map(self) -> dict[str, Node]:
        return dict(zip(map(_ID, self.nodes), self.nodes))  # (the last node of an id; made in C)

    @cached_property
    def index_of(self) -> dict[str, int]:
        """Each node id's position in ``nodes`` (of the last node with that id, as ``node_map``):
        the integer graphs of the reachability checks and of the executor's compiled form."""
        return dict(zip(map(_ID, self.nodes), range(len(self.nodes))))  # (made in C)

    @cached_property
    def edge_ends(self) -> tuple[list[int | None], list[int | None]]:
        """Each edge's source and target position in ``nodes`` (``index_of``; None for a
        ``$name`` or an unknown id), made in C: the integer graph the single-activity checks walk
        and the executor compiles, read once for both."""
        where = self.index_of.get
        return list(map(where, map(_SOURCE, self.edges))), list(map(where, map(_TARGET, self.edges)))

    @cached_property
    def lane_map(self) -> dict[str, Lane]:
        return {lane.name: lane for lane in self.lanes}

    @cached_property
    def parameter_map(self) -> dict[str, Parameter]:
        return {p.name: p for p in self.parameters}

    @cached_property
    def output_map(self) -> dict[str, Parameter]:
        return {p.name: p for p in self.outputs}

    def node(self, node_id: str) -> Node:
        return self.node_map[node_id]

    def incoming(self, node_id: str) -> list[Edge]:
        return self._incoming.get(node_id, [])

    def outgoing(self, node_id: str) -> list[Edge]:
        return self._outgoing.get(node_id, [])

    @cached_property
    def _incoming(self) -> dict[str, list[Edge]]:
        table: dict[str, list[Edge]] = {}
        for edge in self.edges:
            table.setdefault(edge.target, []).append(edge)
        return table

    @cached_property
    def _outgoing(self) -> dict[str, list[Edge]]:
        table: dict[str, list[Edge]] = {}
        for edge in self.edges:
            table.setdefault(edge.source, []).append(edge)
        return table

    def calls(self) -> list[Node]:
        return list(self._calls)

    @cached_property
    def _calls(self) -> tuple[Node, ...]:  # asked for by every library check: one walk of the nodes
        call = NodeKind.CALL
        return tuple(n for n in self.nodes if n.kind is call)
