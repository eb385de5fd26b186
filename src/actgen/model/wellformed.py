"""Well-formedness of one activity, checked without its library: every problem at once.

Each check is a function from an activity to diagnostics, so a loader (YAML, XMI) and the
library run the same list. Cross-activity checks (calls, arguments, layers) live in
``actgen.library``.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from itertools import compress, repeat
from operator import is_

from actgen.errors import Diagnostic, Severity
from actgen.model.elements import Activity, Edge, Node, NodeKind, is_boundary_ref
from actgen.model.types import known_type_names, parse_type, value_matches
from actgen.model.wellformed_columns import (
    MAX_DURATION_S,
    REQUIRED_FIELD,
    arities_hold,
    in_flow_order,
    no_guards,
    node_to_node,
    plain_fields,
    reached_in_flow_order,
)
from actgen.suggest import did_you_mean

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from types import ModuleType

    from actgen.model.expr import Expr


Check = Callable[[Activity], Iterator[Diagnostic]]


def _expressions() -> ModuleType:
    """``actgen.model.expr``, imported at the first guard or expression duration: a model with
    none (and ``validate`` from the cache) does not pay for its records and patterns."""
    from actgen.model import expr

    return expr


def _diag(code: str, message: str, loc, element: str | None, severity: Severity = Severity.ERROR) -> Diagnostic:
    return Diagnostic(code=code, message=message, location=loc, element=element, severity=severity)


def check_duplicate_ids(activity: Activity) -> Iterator[Diagnostic]:
    seen: dict[str, int | None] = {}
    for node in activity.nodes if len(activity.index_of) < activity.node_count else ():
        if node.id in seen:
            first = seen[node.id]
            where = f" (first defined at line {first})" if first else ""
            yield _diag("duplicate-id", f"node id {node.id!r} is defined twice{where}", node.loc, node.id)
        else:
            seen[node.id] = node.loc.line
    names: set[str] = set()
    for param in (*activity.parameters, *activity.outputs):
        if param.name in names:
            yield _diag(
                "duplicate-parameter", f"parameter or output {param.name!r} is declared twice", param.loc, param.name
            )
        names.add(param.name)
    lanes: set[str] = set()
    for lane in activity.lanes:
        if lane.name in lanes:
            yield _diag("duplicate-lane", f"lane {lane.name!r} is declared twice", lane.loc, lane.name)
        lanes.add(lane.name)


def check_types(activity: Activity) -> Iterator[Diagnostic]:
    pins = [] if activity.all_empty("outputs") else [pin for node in activity.nodes for pin in node.outputs]
    for item in (*activity.parameters, *activity.outputs, *pins):
        if parse_type(item.type) is None:
            yield _diag(
                "unknown-type",
                f"unknown type {item.type!r}; known types: {', '.join(known_type_names())}",
                item.loc,
                item.name,
            )


def check_defaults(activity: Activity) -> Iterator[Diagnostic]:
    """A default must be a value of its parameter's type: ``{type: float, default: fast}`` would
    otherwise pass every check and reach the robot as the string 'fast'."""
    for param in activity.parameters:
        expected = parse_type(param.type)
        if not param.has_default or param.default is None or expected is None or value_matches(param.default, expected):
            continue
        shown = repr(param.default)[:60]
        yield Diagnostic(
            "bad-default",
            f"default {shown} of parameter {param.name!r} is not a {expected.value}",
            param.loc,
            param.name,
            hint=f"give a {expected.value} default (or none, making the parameter required)",
        )


def check_edges(activity: Activity) -> Iterator[Diagnostic]:
    if node_to_node(activity):
        return
    nodes = activity.index_of  # the ids of node_map, without building it
    for edge, source, target in zip(activity.edges, *activity.edge_ends):
        if (
            source is not None
            and target is not None
            and edge.source_pin is None
            and edge.source[0] != "$"
            and edge.target[0] != "$"
        ):
            continue  # node to node, no pin: nothing below can be wrong
        for end, pin, role in ((edge.source, edge.source_pin, "source"), (edge.target, edge.target_pin, "target")):
            if is_boundary_ref(end):
                yield from _check_boundary(activity, edge, end[1:], role)
            elif end not in nodes:
                yield _diag(
                    "unknown-node",
                    f"edge {edge.describe()} names unknown {role} node {end!r}{did_you_mean(end, nodes)}",
                    edge.loc,
                    end,
                )
            elif pin and role == "source":
                node = activity.node_map[end]
                if node.kind is NodeKind.ACTION and pin not in {p.name for p in node.outputs}:
                    known = ", ".join(p.name for p in node.outputs) or "none"
                    yield _diag(
                        "unknown-pin",
                        f"action {end!r} has no output pin {pin!r}{did_you_mean(pin, known.split(', '))} (it has: "
                        f"{known})",
                        edge.loc,
                        end,
                    )


def _check_boundary(activity: Activity, edge: Edge, name: str, role: str) -> Iterator[Diagnostic]:
    table = activity.parameter_map if role == "source" else activity.output_map
    what = "parameter" if role == "source" else "output"
    if name not in table:
        known = ", ".join(table) or "none"
        yield _diag(
            "unknown-parameter",
            f"edge {edge.describe()}: the activity has no {what} {name!r}{did_you_mean(name, table)} (it has: {known})",
            edge.loc,
            f"${name}",
        )


def check_lanes(activity: Activity) -> Iterator[Diagnostic]:
    lanes = activity.lane_map
    used = set(activity.node_column("lane"))
    used.discard(None)
    if used.issubset(lanes):  # every node in a declared lane (or in none): no step per node
        return
    for node in activity.nodes:
        if node.lane is not None and node.lane not in lanes:
            known = ", ".join(lanes) or "none declared"
            yield _diag(
                "unknown-lane",
                f"node is in unknown lane {node.lane!r}{did_you_mean(node.lane, lanes)}; lanes: {known}",
                node.loc,
                node.id,
            )


_MISSING = {  # the message for a node lacking its kind's REQUIRED_FIELD
    NodeKind.ACTION: "an action node needs 'op' naming a device operation (or 'noop')",
    NodeKind.CALL: "a call node needs 'behavior' naming the activity it calls",
    **{kind: f"a {kind.value} node needs 'signal'" for kind in (NodeKind.SEND, NodeKind.ACCEPT)},
}


def check_node_fields(activity: Activity) -> Iterator[Diagnostic]:
    if plain_fields(activity):
        return
    for node in activity.nodes:
        field = REQUIRED_FIELD.get(node.kind)
        if field is not None and not getattr(node, field):
            yield _diag(f"missing-{field}", _MISSING[node.kind], node.loc, node.id)
        duration = node.duration
        if duration is not None and isinstance(duration, (int, float)) and not 0 <= duration <= MAX_DURATION_S:
            problem = "is negative" if duration < 0 else f"is not a number of seconds in 0..{MAX_DURATION_S:g}"
            yield _diag("bad-duration", f"duration {duration} {problem}", node.loc, node.id)  # NaN too
        if not node.args:
            continue
        for name, value in node.args.items():
            if isinstance(value, str) and value.startswith("$") and value[1:] not in activity.parameter_map:
                known = ", ".join(activity.parameter_map) or "none"
                hint = did_you_mean(value[1:], activity.parameter_map)
                yield _diag(
                    "unknown-parameter",
                    f"argument {name!r} refers to unknown parameter {value!r}{hint} (parameters: {known})",
                    node.loc,
                    node.id,
                )


def check_initial(activity: Activity) -> Iterator[Diagnostic]:
    if NodeKind.INITIAL not in activity.kinds:
        yield _diag("no-initial", "the activity has no initial node", activity.loc, activity.name)


def _of_kind(nodes: tuple[Node, ...], kinds: list[NodeKind], kind: NodeKind) -> list[Node]:
    """The nodes of one kind, in node order, picked in C (an identity test of each node's kind,
    ``kinds`` the nodes' kinds in order) instead of a Python test per node."""
    return list(compress(nodes, map(is_, kinds, repeat(kind))))


def _roots(activity: Activity, initials: list[Node], accepts: list[Node]) -> list[str]:
    """Where tokens start: initial nodes, and accept nodes with no incoming edge (fUML)."""
    return [n.id for n in initials] + [n.id for n in accepts if not activity.incoming(n.id)]


def _signal_links(
    index_of: dict[str, int], accept_nodes: list[Node], send_nodes: list[Node]
) -> tuple[dict[int, list[int]], dict[int, list[int]]]:
    """A send enables the accepts of its signal in other lanes: send -> accepts, accept -> sends
    (by node index, ``index_of``: the last node of an id, as ``node_map``)."""
    accepts: dict[str, list[int]] = {}
    sends: dict[str, list[int]] = {}
    for node in accept_nodes:
        if node.signal:
            accepts.setdefault(node.signal, []).append(index_of[node.id])
    for node in send_nodes:
        if node.signal:
            sends.setdefault(node.signal, []).append(index_of[node.id])
    return _links(sends, accepts), _links(accepts, sends)


def _links(sources: dict[str, list[int]], targets: dict[str, list[int]]) -> dict[int, list[int]]:
    """Each source node's targets over every signal it has: a repeated id is one node (the last),
    which may send or accept several signals (one link per signal lost all but the last)."""
    links: dict[int, list[int]] = {}
    for signal, ids in sources.items():
        found = targets.get(signal)
        if found:
            for node in ids:
                links.setdefault(node, []).extend(found)
    return links


def _reach(start: Iterable[int], following: list[list[int]], links: dict[int, list[int]]) -> bytearray:
    """Marks of the nodes reached from ``start`` along ``following`` (node index -> the indices
    one edge away) and signal links."""
    seen = bytearray(len(following))
    queue = []
    push = queue.append
    for node in start:
        if not seen[node]:
            seen[node] = 1
            push(node)
    for node in queue:  # the list grows as it is walked: breadth first, no deque needed
        for nxt in following[node]:
            if not seen[nxt]:
                seen[nxt] = 1
                push(nxt)
        if links:
            for nxt in links.get(node, ()):
                if not seen[nxt]:
                    seen[nxt] = 1
                    push(nxt)
    return seen


def _neighbours(activity: Activity) -> tuple[list[list[int]], list[list[int]]]:
    """Successors and predecessors by node index, over the edges between two nodes (an edge to a
    $parameter or an unknown id leads nowhere a walk could go on from)."""
    successors: list[list[int]] = [[] for _ in activity.nodes]
    predecessors: list[list[int]] = [[] for _ in activity.nodes]
    for source, target in zip(*activity.edge_ends):
        if source is not None and target is not None:
            successors[source].append(target)
            predecessors[target].append(source)
    return successors, predecessors


def check_reachability(activity: Activity) -> Iterator[Diagnostic]:
    if reached_in_flow_order(activity):
        return
    index_of, nodes = activity.index_of, activity.nodes
    kinds = activity.kinds
    accepts = _of_kind(nodes, kinds, NodeKind.ACCEPT)
    roots = [index_of[i] for i in _roots(activity, _of_kind(nodes, kinds, NodeKind.INITIAL), accepts)]
    if not roots:
        return
    ends = _of_kind(nodes, kinds, NodeKind.FINAL) + _of_kind(nodes, kinds, NodeKind.FLOW_FINAL)  # (walk: any order)
    finals = [index_of[n.id] for n in ends]
    all_reached, all_finish = in_flow_order(activity, roots, finals)
    if all_reached and (all_finish or not finals):
        if not finals:
            yield _diag("no-final", "the activity has no final or flow-final node", activity.loc, activity.name)
        return  # (signal links only add to what is reached)
    forward, backward = _signal_links(index_of, accepts, _of_kind(nodes, kinds, NodeKind.SEND))
    successors, predecessors = _neighbours(activity)
    reached = bytearray(b"\x01") * len(nodes) if all_reached else _reach(roots, successors, forward)
    if reached.count(1) < len(activity.nodes):
        for node in activity.nodes:
            if not reached[index_of[node.id]]:
                yield _diag(
                    "unreachable", f"{node.kind.value} node cannot be reached from an initial node", node.loc, node.id
                )
    if not finals:
        yield _diag("no-final", "the activity has no final or flow-final node", activity.loc, activity.name)
        return
    can_finish = _reach(finals, predecessors, backward)
    if can_finish.count(1) == len(index_of):  # every node can finish: the common case, no walk
        return
    for node in activity.nodes:
        index = index_of[node.id]
        if reached[index] and not can_finish[index]:
            yield _diag(
                "no-path-to-final",
                f"no final node can be reached from this {node.kind.value} node",
                node.loc,
                node.id,
            )


def check_arity(activity: Activity) -> Iterator[Diagnostic]:
    # edges by the position of the node an end names (Activity.edge_ends: the last node of an id,
    # so a node's count is that of its id); counts of integers, made in C
    if arities_hold(activity):
        return
    sources, targets = activity.edge_ends
    outgoing_of, incoming_of, index_of = Counter(sources).get, Counter(targets).get, activity.index_of
    fork, join, initial = NodeKind.FORK, NodeKind.JOIN, NodeKind.INITIAL
    final, flow_final = NodeKind.FINAL, NodeKind.FLOW_FINAL
    for node in activity.nodes:
        kind = node.kind
        if kind is fork and (outgoing := outgoing_of(index_of[node.id], 0)) < 2:
            yield _diag("fork-arity", f"a fork needs at least two outgoing edges, it has {outgoing}", node.loc, node.id)
        elif kind is join and (incoming := incoming_of(index_of[node.id], 0)) < 2:
            yield _diag("join-arity", f"a join needs at least two incoming edges, it has {incoming}", node.loc, node.id)
        elif kind is initial and incoming_of(index_of[node.id]):
            yield _diag("initial-incoming", "an initial node cannot have incoming edges", node.loc, node.id)
        elif (kind is final or kind is flow_final) and outgoing_of(index_of[node.id]):
            yield _diag("final-outgoing", "a final node cannot have outgoing edges", node.loc, node.id)


def check_guards(activity: Activity) -> Iterator[Diagnostic]:
    if no_guards(activity) and NodeKind.DECISION not in activity.kinds:
        return
    for edge in activity.edges:
        if edge.guard is None or edge.is_else:
            continue
        expr = _expressions()
        try:
            expr.parse(edge.guard)
        except expr.ExpressionError as exc:
            yield _diag("guard-syntax", f"guard of edge {edge.describe()}: {exc}", edge.loc, edge.source)
    decision = NodeKind.DECISION  # looked up once, not per node
    for node in activity.nodes:
        if node.kind is not decision:
            continue
        branches = activity.outgoing(node.id)
        unguarded = [e for e in branches if e.guard is None]
        elses = [e for e in branches if e.is_else]
        if unguarded and len(branches) > 1:
            yield _diag(
                "unguarded-branch",
                f"decision branch(es) without a guard: {', '.join(e.describe() for e in unguarded)}",
                unguarded[0].loc,
                node.id,
            )
        if len(elses) > 1:
            yield _diag("multiple-else", "a decision may have at most one 'else' branch", elses[1].loc, node.id)


def check_durations(activity: Activity) -> Iterator[Diagnostic]:
    if not any(issubclass(kind, str) for kind in set(map(type, activity.node_column("duration")))):
        return  # no expression: nothing to parse
    known = set(activity.parameter_map)
    for node in activity.nodes:
        if isinstance(node.duration, str):
            expressions = _expressions()
            try:
                expr = expressions.parse(node.duration)
            except expressions.ExpressionError as exc:
                yield _diag("duration-syntax", f"duration: {exc}", node.loc, node.id)
                continue
            names = expressions.free_names(expr)
            unknown = sorted(n for n in names if n not in known)
            if unknown:
                yield _diag(
                    "duration-unknown-name",
                    f"duration {node.duration!r} reads unknown parameter(s) {', '.join(unknown)}",
                    node.loc,
                    node.id,
                )
            elif not names:  # a constant such as "1e400" (YAML reads it as text): check its value now
                yield from _constant_duration(expr, node)


def _constant_duration(expr: Expr, node: Node) -> Iterator[Diagnostic]:
    expressions = _expressions()
    try:
        value = expressions.evaluate(expr, {})
    except (expressions.ExpressionError, ArithmeticError, TypeError, ValueError) as exc:
        yield _diag("bad-duration", f"duration {node.duration!r} cannot be computed: {exc}", node.loc, node.id)
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= MAX_DURATION_S:
        yield _diag(
            "bad-duration",
            f"duration {node.duration!r} is not a number of seconds in 0..{MAX_DURATION_S:g}",
            node.loc,
            node.id,
        )


def guard_names(activity: Activity, call_outputs: dict[str, list[str]]) -> set[str]:
    """Names a guard may read: parameters, ``value`` (the decision's input) and output pins,
    bare and as ``node.pin``. ``call_outputs`` maps call node ids to their callee's outputs."""
    names = set(activity.parameter_map) | {"value"}
    for node in activity.nodes:
        pins = [p.name for p in node.outputs] + call_outputs.get(node.id, [])
        for pin in pins:
            names.add(pin)
            names.add(f"{node.id}.{pin}")
    return names


def check_guard_names(
    activity: Activity, call_outputs: dict[str, list[str]], unresolved: frozenset[str] = frozenset()
) -> Iterator[Diagnostic]:
    """Guards that read names nothing provides fail at load time, not mid-run. ``unresolved``:
    call nodes whose callee is unknown; their pins are that error's, not a second one (no cascade)."""
    if no_guards(activity):
        return
    known: set[str] | None = None  # built at the first guard
    for edge in activity.edges:
        if edge.guard is None or edge.is_else:
            continue
        if known is None:
            known = guard_names(activity, call_outputs)
        expressions = _expressions()
        try:
            expr = expressions.parse(edge.guard)
        except expressions.ExpressionError:
            continue  # reported by check_guards
        unknown = sorted(
            name
            for name in expressions.free_names(expr)
            if name not in known and name.split(".", 1)[0] not in unresolved
        )
        if unknown:
            yield _diag(
                "guard-unknown-name",
                f"guard {edge.guard!r} of edge {edge.describe()} reads unknown name(s) {', '.join(unknown)}",
                edge.loc,
                edge.source,
            )


CHECKS: tuple[Check, ...] = (
    check_duplicate_ids,
    check_types,
    check_defaults,
    check_edges,
    check_lanes,
    check_node_fields,
    check_initial,
    check_reachability,
    check_arity,
    check_guards,
    check_durations,
)


def check_activity(activity: Activity) -> list[Diagnostic]:
    """Every well-formedness problem of one activity."""
    return [d for check in CHECKS for d in check(activity)]
