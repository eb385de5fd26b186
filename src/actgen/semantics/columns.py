"""``compile_activity`` straight from a loader's columns, so that a run of a plain model makes no
node or edge record at all.

A big model's nodes and edges stay columns (``model.elements.Columns``) until something reads the
records; for 100,000 of each (and their 200,000 locations) making them cost about as much as the
compile itself, only to be read once here. This reads the columns (``Activity.node_column``,
``edge_column``, ``edge_ends``, ``kinds``, ``all_empty``), finds over whole columns (in C) the
nodes and edges that are not of the common shape, compiles the common ones in one pass each and
every other one by the rules of ``compiled.py`` through a ``_Row`` (a record is made only for a
message's location). The same form as from the records, field by field
(tests/semantics/test_compile_columns.py).
"""

from __future__ import annotations

from collections import Counter
from itertools import compress, repeat
from operator import attrgetter, is_not

from actgen.model.elements import Activity, NodeKind
from actgen.semantics.builtins import BUILTINS
from actgen.semantics.compiled import _edge, _node, _Row, starts
from actgen.semantics.form import _NO_ARGS, ANY_INPUT_KINDS, NO_NODE, CEdge, CNode, CompiledActivity, InputGroup

_ACTION, _ACCEPT, _DECISION, _INITIAL = NodeKind.ACTION, NodeKind.ACCEPT, NodeKind.DECISION, NodeKind.INITIAL
_SOURCE, _TARGET, _PARAM = attrgetter("source"), attrgetter("target"), attrgetter("param")
_PLAIN_DURATIONS = frozenset({float, type(None)})
_NONE = repeat(None)
_ANY_INPUT = {id(kind): kind in ANY_INPUT_KINDS if kind is not _ACTION else False for kind in NodeKind}
_ACCEPT_OF = {id(kind): kind is _ACCEPT for kind in NodeKind}


def compile_columns(activity: Activity) -> CompiledActivity:
    """The compiled form of ``activity`` read from its columns (``compiled.compile_activity``)."""
    edges = _edges(activity)
    count = activity.node_count
    alone = list(zip(range(len(edges))))  # each edge number as a 1-tuple (made in C), shared by both ends
    incoming = _by_end(list(map(_TARGET, edges)), count, alone)
    outgoing = _by_end(list(map(_SOURCE, edges)), count, alone)
    compiled = CompiledActivity(activity=activity, nodes=[], edges=edges)
    compiled.param_edges = list(compress(range(len(edges)), map(is_not, map(_PARAM, edges), _NONE)))
    column = activity.node_column
    known = {field: empty for field, empty in (("args", {}), ("outputs", ())) if activity.all_empty(field)}
    irregular = _irregular(activity, edges, incoming, known)
    nodes = compiled.nodes = _common_nodes(activity, edges, incoming, outgoing)
    for number in sorted(irregular):  # compiled one by one, in node order (the first bad one is reported)
        row = _Row(column, lambda: activity.nodes, number, known)
        nodes[number] = _node(activity, number, row, [edges[e] for e in incoming[number]], outgoing[number])
    starts(compiled, sorted(irregular.union(activity.kind_positions.get(_INITIAL, ()))))
    return compiled


def _common_nodes(activity: Activity, edges: list[CEdge], incoming: list, outgoing: list) -> list[CNode]:
    """Every node compiled as the common node (``compiled.compile_records``' own: one control edge
    in, no arguments or pins, a number of seconds or none), column by column; ``compile_columns``
    then replaces the others."""
    column = activity.node_column
    ids, kinds, lanes, ops = column("id"), activity.kinds, column("lane"), column("op")
    count = len(ids)
    sequential_of = {lane.name: not lane.concurrent for lane in activity.lanes}  # as lane_map: the last of a name
    sequential_of[""] = True  # (no lane: sequential)
    sequential = list(map(sequential_of.get, lanes, repeat(True)))
    durations = column("duration")
    if durations.count(None) == count:
        durations = repeat(0.0)
    else:
        durations = [0.0 if given is None else given for given in durations]
    builtins, instant = repeat(None), repeat(False)
    if not BUILTINS.keys().isdisjoint(ops):
        get = BUILTINS.get
        builtins = [get(op) if kind is _ACTION and op else None for kind, op in zip(kinds, ops)]
        instant = [
            builtin is not None and duration == 0.0 and (lane is None or not sequential)
            for builtin, duration, lane, sequential in zip(builtins, durations, lanes, sequential)
        ]
    weights = repeat(1)
    if activity.edge_column("weight").count(1) != len(edges):
        weights = [edges[into[0]].weight if into else 1 for into in incoming]
    names = column("name")
    labels = ids if names.count("") == count else [name or node_id for name, node_id in zip(names, ids)]
    any_input = map(_ANY_INPUT.__getitem__, map(id, kinds))  # by kind, without an enum's hash (in Python)
    is_accept = map(_ACCEPT_OF.__getitem__, map(id, kinds))
    groups = zip(map(InputGroup, _NONE, incoming, weights))  # (the 1-tuples made in C)
    return list(map(
        CNode, range(count), ids, kinds, lanes, sequential, ops, builtins, column("behavior"), column("signal"),
        repeat(_NO_ARGS), repeat(_NO_ARGS), durations, repeat(()), groups, outgoing, _NONE, _NONE, labels, any_input,
        is_accept, instant,
    ))  # fmt: skip


def _edges(activity: Activity) -> list[CEdge]:
    """The compiled edges: all at once (made by ``map``) when every one is node to node without
    a guard or a source pin, else one by one, those of another shape by ``compiled._edge``."""
    sources, targets = activity.edge_ends
    column = activity.edge_column
    source_pins, target_pins, guards, weights = map(column, ("source_pin", "target_pin", "guard", "weight"))
    total = len(sources)
    ids = activity.node_column("id")
    if (
        None not in sources
        and None not in targets
        and source_pins.count(None) == total
        and guards.count(None) == total
        and "\n$" not in "\n" + "\n".join(ids)  # (both ends name nodes, and no node id reads as a $name)
    ):
        return list(map(CEdge, range(total), sources, targets, _NONE, target_pins, _NONE, repeat(False), weights, _NONE,
                        _NONE))  # fmt: skip
    source_texts, target_texts = column("source"), column("target")
    edges: list[CEdge] = []
    append = edges.append
    for number, (source, target, pin, guard) in enumerate(zip(sources, targets, source_pins, guards)):
        if (
            source is not None
            and target is not None
            and guard is None
            and pin is None
            and source_texts[number][0] != "$"
            and target_texts[number][0] != "$"
        ):
            append(CEdge(number, source, target, None, target_pins[number], None, False, weights[number], None, None))
        else:
            append(_edge(activity, number, _Row(column, lambda: activity.edges, number, {}), source, target))
    return edges


def _by_end(ends: list[int], count: int, alone: list[tuple[int]]) -> list[tuple[int, ...]]:
    """Each node's edges (numbers, in model order) by one of their ends (``ends``, NO_NODE for
    none): a node with one edge there gets its edge's tuple of ``alone``, one with none the
    empty tuple (one object each: a chain's edge is its source's outgoing and its target's input)."""
    table = dict(zip(ends, alone))
    if len(table) < len(ends):  # some node has several edges at that end
        several: dict[int, list[int]] = {end: [] for end, edges in Counter(ends).items() if edges > 1}
        for number, end in enumerate(ends):
            if end in several:
                several[end].append(number)
        table.update((end, tuple(numbers)) for end, numbers in several.items())
    table.pop(NO_NODE, None)
    return list(map(table.get, range(count), repeat(())))


def _irregular(activity: Activity, edges: list[CEdge], incoming: list[tuple[int, ...]], known: dict) -> set[int]:
    """The nodes not of the common shape (``compiled.compile_records``' test): not one edge in, a
    pin on it, a decision, arguments, output pins, a duration that is not a number of seconds."""
    count = len(incoming)
    found = set(compress(range(count), map((1).__ne__, map(len, incoming))))
    found.update(activity.kind_positions.get(_DECISION, ()))
    if activity.edge_column("target_pin").count(None) != len(edges):
        found.update(e.target for e in edges if e.target_pin is not None and e.target != NO_NODE)
    for field in ("args", "outputs"):
        if field not in known:
            found.update(compress(range(count), activity.node_column(field)))
    durations = activity.node_column("duration")
    if not _PLAIN_DURATIONS.issuperset(map(type, durations)):
        found.update(n for n, d in enumerate(durations) if d is not None and d.__class__ is not float)
    return found
