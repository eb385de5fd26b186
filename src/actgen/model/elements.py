"""The activity metamodel: immutable records of activities, lanes, nodes and edges.

It knows nothing of files, YAML, XMI or devices; loaders build it, and every element keeps the
source location it came from so that every error and finding can point at it.

The records are hand-written frozen records (``actgen.records``), not pydantic models or
dataclasses: the loaders check every value with its file and line before building one, so a
second validation only cost time, and a dataclass's ``__init__`` and class making cost more
(``object.__setattr__`` per field; ``dataclasses`` and ``inspect`` at import). ``model_copy``
and ``model_fields`` keep the names code written against the pydantic records uses.
"""

from __future__ import annotations

from enum import Enum
from itertools import compress, islice, repeat
from operator import attrgetter, is_

from actgen.errors import SourceLocation
from actgen.records import Record, cached, frozen

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any

_NOWHERE = SourceLocation()
_ID = attrgetter("id")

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
NODE_KINDS = {kind.value: kind for kind in NodeKind}  # a kind by its text, for readers (NodeKind(text): 1 us)

NOOP_OP = "noop"
VALUE_OP = "value"
# Operations that compute instead of driving a device; allowed in every layer.
PURE_OPS = frozenset({NOOP_OP, VALUE_OP})


class EdgeKind(str, Enum):
    CONTROL = "control"
    OBJECT = "object"


def _tuple(value: Any) -> tuple:
    return value if value.__class__ is tuple else tuple(value)


@frozen
class Parameter(Record):
    """A start-time input or an output of an activity (the ports on its border in the paper)."""

    __slots__ = FIELDS = ("name", "type", "default", "has_default", "unit", "range", "doc", "loc")
    name: str
    type: str
    default: Any
    has_default: bool
    unit: str | None
    range: tuple[float, float] | None  # declared [low, high] of a number (the verifier's domain)
    doc: str
    loc: SourceLocation

    def _fill(
        self,
        name: str,
        type: str = "any",  # noqa: A002 - the field's name in the model format
        default: Any = None,
        has_default: bool = False,
        unit: str | None = None,
        range: tuple[float, float] | None = None,  # noqa: A002
        doc: str = "",
        loc: SourceLocation = _NOWHERE,
    ) -> None:
        self.name, self.type, self.default, self.has_default = name, type, default, has_default
        self.unit, self.range = unit, range if range is None or range.__class__ is tuple else tuple(range)
        self.doc, self.loc = doc, loc
        self.__class__ = Parameter


@frozen
class Pin(Record):
    """An output pin of an action node: a value the device operation produces."""

    __slots__ = FIELDS = ("name", "type", "range", "loc")
    name: str
    type: str
    range: tuple[float, float] | None
    loc: SourceLocation

    def _fill(
        self,
        name: str,
        type: str = "any",  # noqa: A002
        range: tuple[float, float] | None = None,  # noqa: A002
        loc: SourceLocation = _NOWHERE,
    ) -> None:
        self.name, self.type, self.loc = name, type, loc
        self.range = range if range is None or range.__class__ is tuple else tuple(range)
        self.__class__ = Pin


@frozen
class Lane(Record):
    """A swimlane: one lifeline (task controller, robot, vision). Sequential unless concurrent."""

    __slots__ = FIELDS = ("name", "concurrent", "doc", "loc")
    name: str
    concurrent: bool
    doc: str
    loc: SourceLocation

    def _fill(self, name: str, concurrent: bool = False, doc: str = "", loc: SourceLocation = _NOWHERE) -> None:
        self.name, self.concurrent, self.doc, self.loc = name, concurrent, doc, loc
        self.__class__ = Lane


@frozen
class Node(Record):
    """One node of an activity; ``kind`` may be given as its text (it becomes the enum)."""

    __slots__ = FIELDS = (
        "id", "kind", "name", "lane", "behavior", "op", "args", "duration", "signal", "outputs", "decision_input",
        "doc", "loc",
    )  # fmt: skip
    id: str
    kind: NodeKind
    name: str
    lane: str | None
    behavior: str | None
    op: str | None
    args: dict[str, Any]
    duration: float | str | None
    signal: str | None
    outputs: tuple[Pin, ...]
    decision_input: str | None
    doc: str
    loc: SourceLocation

    def _fill(
        self,
        id: str,  # noqa: A002
        kind: NodeKind | str,
        name: str = "",
        lane: str | None = None,
        behavior: str | None = None,
        op: str | None = None,
        args: dict[str, Any] | None = None,
        duration: float | str | None = None,
        signal: str | None = None,
        outputs: tuple[Pin, ...] = (),
        decision_input: str | None = None,
        doc: str = "",
        loc: SourceLocation = _NOWHERE,
    ) -> None:
        self.id = id
        self.kind = kind if kind.__class__ is NodeKind else NodeKind(kind)
        self.name = name
        self.lane = lane
        self.behavior = behavior
        self.op = op
        self.args = {} if args is None else args  # one dict each, as a default factory gives
        self.duration = duration
        self.signal = signal
        self.outputs = outputs if outputs.__class__ is tuple else tuple(outputs)
        self.decision_input = decision_input
        self.doc = doc
        self.loc = loc
        self.__class__ = Node

    @property
    def label(self) -> str:
        return self.name or self.id


@frozen
class Edge(Record):
    """A control or object flow. ``source``/``target`` are node ids, or ``$name`` for the
    activity's own parameters (as a source) and outputs (as a target)."""

    __slots__ = FIELDS = ("source", "target", "source_pin", "target_pin", "guard", "weight", "kind", "name", "loc")
    source: str
    target: str
    source_pin: str | None
    target_pin: str | None
    guard: str | None
    weight: int
    kind: EdgeKind
    name: str
    loc: SourceLocation

    def _fill(
        self,
        source: str,
        target: str,
        source_pin: str | None = None,
        target_pin: str | None = None,
        guard: str | None = None,
        weight: int = 1,
        kind: EdgeKind | str = EdgeKind.CONTROL,
        name: str = "",
        loc: SourceLocation = _NOWHERE,
    ) -> None:
        self.source = source
        self.target = target
        self.source_pin = source_pin
        self.target_pin = target_pin
        self.guard = guard
        self.weight = weight
        self.kind = kind if kind.__class__ is EdgeKind else EdgeKind(kind)
        self.name = name
        self.loc = loc
        self.__class__ = Edge

    @property
    def is_else(self) -> bool:
        return is_else_guard(self.guard)

    def describe(self) -> str:
        source = f"{self.source}.{self.source_pin}" if self.source_pin else self.source
        target = f"{self.target}.{self.target_pin}" if self.target_pin else self.target
        return f"{source} -> {target}"


def is_else_guard(guard: str | None) -> bool:
    """Whether an edge's ``guard`` is the ``else`` branch (read from a record or a column)."""
    return guard is not None and guard.strip() == ELSE_GUARD


class Columns:
    """Records not made yet: each field's values in order, as a loader's column path has them
    (a list, or an iterator such as ``repeat(None)`` for a field all records share). An activity
    given these for its nodes or edges makes the records when they are first read; until then its
    checks read the columns (``Activity.node_column``): ``validate`` of a big library makes none."""

    __slots__ = ("maker", "fields", "values", "count", "empty")

    def __init__(
        self,
        maker: Any,
        fields: tuple[str, ...],
        values: dict[str, Any],
        count: int,
        empty: frozenset[str] = frozenset(),
    ):
        """``empty``: fields the loader knows to be empty in every record (``args``: {} each)."""
        self.maker, self.fields, self.values, self.count, self.empty = maker, fields, values, count, empty

    def column(self, field: str) -> list[Any]:
        values = self.values[field]
        if values.__class__ is not list:
            values = self.values[field] = list(islice(values, self.count))
        return values

    def records(self) -> tuple[Any, ...]:
        """The records, ``maker`` over the columns in field order (made once, by the activity)."""
        return tuple(map(self.maker, *map(self.values.__getitem__, self.fields)))


def _records(activity: Activity, field: str) -> tuple:
    """``nodes`` or ``edges`` of an activity made from columns: the records, made at the first read."""
    state = activity.__dict__
    columns = state.get(f"_{field}_columns")
    if columns is None:  # another thread made them meanwhile
        return state[field]
    records = state.setdefault(field, columns.records())  # made before the columns go: a failure leaves them
    state.pop(f"_{field}_columns", None)
    return records


class _Lazy:
    """The ``nodes`` or ``edges`` of an activity built from ``Columns`` (a non-data descriptor: the
    records, once made, are read from the instance's ``__dict__``, as for any activity)."""

    def __init__(self, field: str):
        self.field = field

    def __get__(self, instance: Any, owner: type | None = None) -> Any:
        if instance is None:
            return self
        return _records(instance, self.field)


def is_boundary_ref(endpoint: str) -> bool:
    """True for ``$name`` endpoints that mean the activity's own parameter or output."""
    return endpoint.startswith("$")


@frozen
class Activity(Record):
    """An activity: its parameters, lanes, nodes and edges (tables over them made on first use)."""

    FIELDS = ("name", "layer", "doc", "parameters", "outputs", "lanes", "nodes", "edges", "loc")  # no slots: caches
    name: str
    layer: Layer
    doc: str
    parameters: tuple[Parameter, ...]
    outputs: tuple[Parameter, ...]
    lanes: tuple[Lane, ...]
    nodes: tuple[Node, ...]
    edges: tuple[Edge, ...]
    loc: SourceLocation

    def __init__(
        self,
        name: str,
        layer: Layer | str,
        doc: str = "",
        parameters: tuple[Parameter, ...] = (),
        outputs: tuple[Parameter, ...] = (),
        lanes: tuple[Lane, ...] = (),
        nodes: tuple[Node, ...] = (),
        edges: tuple[Edge, ...] = (),
        loc: SourceLocation = _NOWHERE,
    ) -> None:
        """``nodes`` and ``edges`` may be ``Columns`` (a loader's): records made when first read."""
        fields = self.__dict__
        fields.update(
            name=name,
            layer=layer if layer.__class__ is Layer else Layer(layer),
            doc=doc,
            parameters=_tuple(parameters),
            outputs=_tuple(outputs),
            lanes=_tuple(lanes),
            loc=loc,
        )
        if nodes.__class__ is Columns:
            fields["_nodes_columns"] = nodes
        else:
            fields["nodes"] = _tuple(nodes)
        if edges.__class__ is Columns:
            fields["_edges_columns"] = edges
        else:
            fields["edges"] = _tuple(edges)

    nodes = _Lazy("nodes")  # type: ignore[assignment]  # (read from __dict__ once there)
    edges = _Lazy("edges")  # type: ignore[assignment]

    @property
    def node_count(self) -> int:
        """How many nodes, without making their records."""
        columns = self.__dict__.get("_nodes_columns")
        return len(self.nodes) if columns is None else columns.count

    @cached
    def node_map(self) -> dict[str, Node]:
        return dict(zip(map(_ID, self.nodes), self.nodes))  # (the last node of an id; made in C)

    @cached
    def index_of(self) -> dict[str, int]:
        """Each node id's position in ``nodes`` (of the last node with that id, as ``node_map``):
        the integer graphs of the reachability checks and of the executor's compiled form."""
        ids = self.node_column("id")
        return dict(zip(ids, range(len(ids))))  # (made in C)

    @cached
    def edge_ends(self) -> tuple[list[int | None], list[int | None]]:
        """Each edge's source and target position in ``nodes`` (``index_of``; None for a
        ``$name`` or an unknown id), made in C: the integer graph the single-activity checks walk
        and the executor compiles, read once for both."""
        where = self.index_of.get
        return list(map(where, self.edge_column("source"))), list(map(where, self.edge_column("target")))

    @cached
    def kinds(self) -> list[NodeKind]:
        """Each node's kind, in node order (made in C): what the single-activity checks pick by."""
        return self.node_column("kind")

    def node_column(self, field: str) -> list[Any]:
        """Each node's ``field``, in node order (made in C): what a check reads first to see,
        without a Python step per node, that it has nothing to report (while the records are not
        made, the loader's own list: read it, never change it)."""
        columns = self.__dict__.get("_nodes_columns")
        if columns is not None:
            return columns.column(field)
        return list(map(attrgetter(field), self.nodes))

    def all_empty(self, field: str) -> bool:
        """Whether every node's ``field`` is empty (``args``, ``outputs``): known without a look
        for the columns of a loader's plain nodes."""
        columns = self.__dict__.get("_nodes_columns")
        if columns is not None and field in columns.empty:
            return True
        return not any(self.node_column(field))

    @cached
    def kind_positions(self) -> dict[NodeKind, list[int]]:
        """Each kind's node positions, in order, kinds in the order they first occur: what the
        checks' verdicts pick by (a pass in C per kind: a model holds a few of the eleven)."""
        kinds = self.kinds
        every = range(len(kinds))
        return {kind: list(compress(every, map(is_, kinds, repeat(kind)))) for kind in dict.fromkeys(kinds)}

    def edge_column(self, field: str) -> list[Any]:
        """Each edge's ``field``, in edge order (made in C), as ``node_column``."""
        columns = self.__dict__.get("_edges_columns")
        if columns is not None:
            return columns.column(field)
        return list(map(attrgetter(field), self.edges))

    @cached
    def lane_map(self) -> dict[str, Lane]:
        return {lane.name: lane for lane in self.lanes}

    @cached
    def parameter_map(self) -> dict[str, Parameter]:
        return {p.name: p for p in self.parameters}

    @cached
    def output_map(self) -> dict[str, Parameter]:
        return {p.name: p for p in self.outputs}

    def node(self, node_id: str) -> Node:
        return self.node_map[node_id]

    def incoming(self, node_id: str) -> list[Edge]:
        return self._incoming.get(node_id, [])

    def outgoing(self, node_id: str) -> list[Edge]:
        return self._outgoing.get(node_id, [])

    @cached
    def _incoming(self) -> dict[str, list[Edge]]:
        table: dict[str, list[Edge]] = {}
        for edge in self.edges:
            table.setdefault(edge.target, []).append(edge)
        return table

    @cached
    def _outgoing(self) -> dict[str, list[Edge]]:
        table: dict[str, list[Edge]] = {}
        for edge in self.edges:
            table.setdefault(edge.source, []).append(edge)
        return table

    def calls(self) -> list[Node]:
        return list(self._calls)

    @cached
    def _calls(self) -> tuple[Node, ...]:  # asked for by every library check: one walk of the nodes
        call = NodeKind.CALL
        if call not in self.kinds:  # (most activities call nothing: no Python step per node)
            return ()
        return tuple(n for n in self.nodes if n.kind is call)
