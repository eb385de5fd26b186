"""An activity compiled once into integer-indexed arrays, so the token game does no name lookups.

Nodes and edges get integer ids (model order). Each node keeps its incoming edges grouped the way
fUML fires it: an action needs one token from every control edge (implicit join) and one value on
every input pin, where several flows into the same pin form one group any of which will do.
Guards and durations are parsed here, once; a model that cannot be compiled is a ``ModelError``.
The data classes of the form are in ``form.py``; an activity whose records are not made yet (a
loader's columns) is compiled from its columns by ``columns.py``, with the rules of this module.
"""

from __future__ import annotations

from typing import Any

from actgen.errors import Diagnostic, ModelError
from actgen.model.elements import Activity, NodeKind, is_else_guard
from actgen.model.expr import Expr, ExpressionError, Literal, compile_expr, parse
from actgen.semantics.builtins import BUILTINS
from actgen.semantics.form import _NO_ARGS, ANY_INPUT_KINDS, NO_NODE, CEdge, CNode, CompiledActivity, InputGroup

__all__ = [
    "ANY_INPUT_KINDS",
    "NO_NODE",
    "CEdge",
    "CNode",
    "CompiledActivity",
    "InputGroup",
    "compile_activity",
    "compiled",
]


def _error(activity: Activity, code: str, message: str, loc: Any, element: str | None) -> ModelError:
    return ModelError([Diagnostic(code, message, loc or activity.loc, element)])


def _guard(activity: Activity, edge: Any) -> Expr | None:
    if edge.guard is None or is_else_guard(edge.guard):
        return None
    try:
        return parse(edge.guard)
    except ExpressionError as exc:
        raise _error(
            activity, "guard-syntax", f"guard of edge {edge.describe()}: {exc}", edge.loc, edge.source
        ) from None


def _duration(activity: Activity, node: Any) -> float | Expr:
    if node.duration is None:
        return 0.0
    if isinstance(node.duration, (int, float)):
        return float(node.duration)
    try:
        return duration_of(node.duration)
    except ExpressionError as exc:
        raise _error(activity, "duration-syntax", f"duration: {exc}", node.loc, node.id) from None


def duration_of(text: str) -> float | Expr:
    """A duration written as an expression: a number when it is a literal one, else the parsed
    expression (evaluated per run). ExpressionError when it does not parse."""
    expr = parse(text)
    return float(expr.value) if isinstance(expr, Literal) and isinstance(expr.value, (int, float)) else expr


class _Row:
    """One node or edge of an activity whose records are not made, read from its columns: the
    records are made (all of them, by the activity) only when a message asks for a location or
    an edge's text. ``known``: fields every row has empty (``Activity.all_empty``), not read."""

    __slots__ = ("_column", "_records", "_index", "_known")

    def __init__(self, column: Any, records: Any, index: int, known: dict[str, Any]):
        self._column, self._records, self._index, self._known = column, records, index, known

    def __getattr__(self, field: str) -> Any:
        if field == "loc":
            return self._records()[self._index].loc
        if field in self._known:
            return self._known[field]
        return self._column(field)[self._index]

    def describe(self) -> str:
        return self._records()[self._index].describe()


def _edge(activity: Activity, number: int, edge: Any, source: int | None, target: int | None) -> CEdge:
    """Edge ``number`` of any shape (``edge``: its record or ``_Row``; ``source``, ``target``: its
    ends' node positions, None for a ``$name`` or an unknown id)."""
    source = NO_NODE if edge.source.startswith("$") else source
    target = NO_NODE if edge.target.startswith("$") else target
    if source is None or target is None:
        missing = edge.source if source is None else edge.target
        raise _error(
            activity, "unknown-node", f"edge {edge.describe()} names unknown node {missing!r}", edge.loc, missing
        )
    guard = _guard(activity, edge)
    return CEdge(
        index=number,
        source=source,
        target=target,
        source_pin=edge.source_pin,
        target_pin=edge.target_pin,
        guard=guard,
        is_else=is_else_guard(edge.guard),
        weight=edge.weight,
        param=edge.source[1:] if source == NO_NODE else None,
        output=edge.target[1:] if target == NO_NODE else None,
        test=compile_expr(guard) if guard is not None else None,
    )


def _record_edges(activity: Activity, incoming: list[list[CEdge]], outgoing: list[list[int]]) -> list[CEdge]:
    """The compiled edges, each also put into its target's ``incoming`` and its source's
    ``outgoing`` (edge numbers) lists, in model order."""
    edges = []
    append = edges.append
    sources, targets = activity.edge_ends  # the node positions shared with the reachability checks
    for number, edge in enumerate(activity.edges):
        source, target = sources[number], targets[number]
        if (
            source is not None
            and target is not None
            and edge.guard is None
            and edge.source_pin is None
            and edge.source[0] != "$"
            and edge.target[0] != "$"
        ):
            cedge = CEdge(number, source, target, None, edge.target_pin, None, False, edge.weight, None, None)
            append(cedge)
            incoming[target].append(cedge)
            outgoing[source].append(number)
            continue  # the common flow, node to node, unguarded
        cedge = _edge(activity, number, edge, source, target)
        append(cedge)
        if cedge.target != NO_NODE:
            incoming[cedge.target].append(cedge)
        if cedge.source != NO_NODE:
            outgoing[cedge.source].append(number)
    return edges


def _groups(incoming: list[CEdge]) -> tuple[InputGroup, ...]:
    groups: list[InputGroup] = []
    by_pin: dict[str, InputGroup] = {}
    for edge in incoming:
        if edge.target_pin is None:
            groups.append(InputGroup(None, (edge.index,), edge.weight))
        elif edge.target_pin in by_pin:
            group = by_pin[edge.target_pin]
            group.edges = group.edges + (edge.index,)
        else:
            group = InputGroup(edge.target_pin, (edge.index,))
            by_pin[edge.target_pin] = group
            groups.append(group)
    return tuple(groups)


def _matches(edge: CEdge, spec: str, activity: Activity) -> bool:
    """Whether ``edge`` is the flow a decision's ``decision_input`` names (node.pin, node or $param)."""
    if spec.startswith("$"):
        return edge.param == spec[1:]
    node_id, _, pin = spec.partition(".")
    source = _node_id(activity, edge.source) if edge.source != NO_NODE else None
    return source == node_id and (not pin or edge.source_pin == pin)


def _node_id(activity: Activity, position: int) -> str:
    nodes = activity.__dict__.get("nodes")  # the records if made, else the loader's id column
    return nodes[position].id if nodes is not None else activity.node_column("id")[position]


def _decision_input(activity: Activity, node: Any, incoming: list[CEdge]) -> tuple[int | None, str | None]:
    """fUML's decisionInputFlow: the edge ``decision_input`` names, else the one object flow that
    comes from a pin or parameter next to control flows; with no such edge, the named value."""
    if node.decision_input:
        for edge in incoming:
            if _matches(edge, node.decision_input, activity):
                # a decision-input flow that is the only incoming flow is the primary flow too
                return (edge.index, None) if len(incoming) > 1 else (None, None)
        return None, node.decision_input.lstrip("$")
    object_edges = [e for e in incoming if e.source_pin or e.param]
    if len(object_edges) == 1 and len(incoming) > 1:
        return object_edges[0].index, None
    return None, None


def compile_activity(activity: Activity) -> CompiledActivity:
    """The indexed form of one activity (callees are compiled separately, when first called):
    from the loader's columns while its records are not made (``compile_columns``), else from
    the records. Either way the same form."""
    made = activity.__dict__  # (records, once made, sit there: model.elements._Lazy)
    if "nodes" not in made or "edges" not in made:
        from actgen.semantics.columns import compile_columns  # (it builds on this module's rules)

        return compile_columns(activity)
    return compile_records(activity)


def compile_records(activity: Activity) -> CompiledActivity:
    """``compile_activity`` from the node and edge records."""
    incoming: list[list[CEdge]] = [[] for _ in activity.nodes]
    outgoing: list[list[int]] = [[] for _ in activity.nodes]
    edges = _record_edges(activity, incoming, outgoing)
    compiled = CompiledActivity(activity=activity, nodes=[], edges=edges)
    compiled.param_edges = [e.index for e in edges if e.param is not None]
    append = compiled.nodes.append
    sequential_of = {lane.name: not lane.concurrent for lane in activity.lanes}  # as lane_map: the last of a name
    for number, node in enumerate(activity.nodes):
        into = incoming[number]
        kind, given = node.kind, node.duration
        if (  # the common node: one control edge in, no arguments or pins, a number of seconds or none
            len(into) != 1
            or into[0].target_pin is not None
            or kind is _DECISION
            or node.args
            or node.outputs
            or (given is not None and given.__class__ is not float)
        ):
            append(_node(activity, number, node, into, tuple(outgoing[number])))
            continue
        lane = node.lane
        sequential = sequential_of.get(lane, True) if lane else True
        duration = 0.0 if given is None else given
        builtin = BUILTINS.get(node.op) if kind is _ACTION and node.op else None
        append(CNode(
            number, node.id, kind, lane, sequential, node.op, builtin, node.behavior, node.signal, _NO_ARGS, _NO_ARGS,
            duration, (), (InputGroup(None, (into[0].index,), into[0].weight),), tuple(outgoing[number]), None, None,
            node.name or node.id, kind in ANY_INPUT_KINDS if kind is not _ACTION else False, kind is _ACCEPT,
            builtin is not None and duration == 0.0 and (lane is None or not sequential),
        ))  # fmt: skip
    starts(compiled, range(len(compiled.nodes)))
    return compiled


_ACTION, _DECISION, _ACCEPT, _INITIAL = NodeKind.ACTION, NodeKind.DECISION, NodeKind.ACCEPT, NodeKind.INITIAL
_STARTS_ALONE = (NodeKind.ACTION, NodeKind.CALL, NodeKind.SEND)  # start without a token, as fUML says
_NUMBER = (int, float)


def _node(activity: Activity, number: int, node: Any, node_incoming: list[CEdge], outgoing: tuple[int, ...]) -> CNode:
    """One node's compiled form (``node``: its record or ``_Row``): input groups, split
    arguments, duration, flags."""
    decision_edge, decision_name = (None, None)
    kind = node.kind
    if kind is _DECISION:
        decision_edge, decision_name = _decision_input(activity, node, node_incoming)
        node_incoming = [e for e in node_incoming if e.index != decision_edge]
    lane = activity.lane_map.get(node.lane) if node.lane else None
    sequential = not (lane.concurrent if lane else False)
    if node.args:
        args = node.args
        param_args = {k: v[1:] for k, v in args.items() if isinstance(v, str) and v.startswith("$")}
        literal_args = {k: v for k, v in args.items() if k not in param_args}
    else:
        literal_args = param_args = _NO_ARGS
    if len(node_incoming) == 1 and node_incoming[0].target_pin is None:
        groups: tuple[InputGroup, ...] = (InputGroup(None, (node_incoming[0].index,), node_incoming[0].weight),)
    else:
        groups = _groups(node_incoming)
    given = node.duration
    duration = 0.0 if given is None else float(given) if given.__class__ in _NUMBER else _duration(activity, node)
    builtin = BUILTINS.get(node.op) if kind is _ACTION and node.op else None
    return CNode(
        number,
        node.id,
        kind,
        node.lane,
        sequential,
        node.op,
        builtin,
        node.behavior,
        node.signal,
        literal_args,
        param_args,
        duration,
        tuple(p.name for p in node.outputs) if node.outputs else (),
        groups,
        outgoing,
        decision_edge,
        decision_name,
        node.name or node.id,
        kind in ANY_INPUT_KINDS if kind is not _ACTION else False,  # (an Enum hashes in Python)
        kind is _ACCEPT,
        builtin is not None and duration == 0.0 and (node.lane is None or not sequential),
    )


def starts(compiled: CompiledActivity, positions: Any) -> None:
    """Where tokens start (initial nodes; actions, calls and sends with no input) and whether
    the activity is a primitive's one device operation. ``positions``: the nodes that may start
    (in order; every other node has an input group)."""
    nodes = compiled.nodes
    for number in positions:
        cnode = nodes[number]
        kind = cnode.kind
        if kind is _INITIAL:
            compiled.roots.append(number)
        elif not cnode.groups and cnode.decision_input is None:
            if kind is _ACCEPT:
                compiled.root_accepts.append(number)
            elif kind in _STARTS_ALONE:
                compiled.roots.append(number)
    compiled.single_action = len(compiled.activity.kind_positions.get(_ACTION, ())) == 1


# Activities are immutable, so their compiled form is kept across runs. Keyed by object id; the
# entry holds the activity itself, so the id cannot be reused while the entry lives.
_COMPILED: dict[int, CompiledActivity] = {}
_COMPILED_LIMIT = 1024


def remember(form: CompiledActivity) -> None:
    """Keep ``form`` as the compiled form of its activity (one decoded from a plan)."""
    if len(_COMPILED) >= _COMPILED_LIMIT:
        _COMPILED.clear()
    _COMPILED[id(form.activity)] = form


def compiled(activity: Activity) -> CompiledActivity:
    """The compiled form of ``activity``, compiled on first use."""
    entry = _COMPILED.get(id(activity))
    if entry is not None and entry.activity is activity:
        return entry
    if len(_COMPILED) >= _COMPILED_LIMIT:
        _COMPILED.clear()
    entry = compile_activity(activity)
    _COMPILED[id(activity)] = entry
    return entry
