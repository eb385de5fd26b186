"""A run's compiled activity kept in the user cache, so that a repeated run skips the load.

The load cache (``loaders.cache``) spares a second command the parsing and checking of its files,
but it still rebuilds every node and edge of the model (with its location), and the executor then
compiles them again: for 100,000 nodes most of the second run. A *plan* is the compiled form
itself (``CompiledActivity``: integer-indexed nodes and edges, the arrays the token game reads),
written as columns of plain JSON values. ``simulate`` keys it by the content of every model file
it was given (paths and bytes), the activity asked for, the size limit and the code that builds
and runs it (``plan_key``); on a hit it runs the decoded plan without loading a library at all.

What a plan leaves out (each node's source location, the model's edges) is read from the model
only if a message needs it: ``PlanActivity`` loads the library then (``load``), so messages are
the same either way.

Safe like the load cache: JSON, never pickle, so an entry can at worst describe a model; an entry
that does not decode into exactly the columns expected (types, lengths, edge and node numbers in
range) is counted corrupt and ignored (``loaders.cache.read_entry``). A plan holds the activity
run and every activity it calls; it is kept only when their literal arguments, parameter defaults
and the values the run starts with (a plan is only for a run given no inputs) are plain JSON
values; anything else is simply not cached.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from itertools import chain
from math import isfinite
from pathlib import Path
from typing import Any

from actgen import __version__
from actgen.codestamp import blake2b, code_stamp
from actgen.model.elements import NODE_KINDS, Activity, NodeKind
from actgen.model.expr import compile_expr, parse
from actgen.semantics.builtins import BUILTINS
from actgen.semantics.compiled import (
    _NO_ARGS,
    ANY_INPUT_KINDS,
    CEdge,
    CNode,
    CompiledActivity,
    InputGroup,
    duration_of,
)

FORM = 1
KIND = "plan"  # the cache sub-folder
_ACTION, _ACCEPT = NodeKind.ACTION, NodeKind.ACCEPT
_fingerprint: str | None = None


class PlanParameter:
    """A parameter or output of a planned activity, as a call reads it."""

    __slots__ = ("name", "has_default", "default")

    def __init__(self, name: str, has_default: bool = False, default: Any = None):
        self.name, self.has_default, self.default = name, has_default, default


class PlanActivity:
    """The activity a plan was compiled from, as the run sees it: its name, parameters and
    outputs (what a call reads), and the model itself (``load``) only if something asks for more
    (a message's edge or location)."""

    def __init__(self, name: str, load: Callable[[], Activity], parameters=(), outputs=()):
        self.name = name
        self.parameters: list[PlanParameter] = list(parameters)
        self.outputs: list[PlanParameter] = list(outputs)
        self._load = load
        self._model: Activity | None = None

    def __getattr__(self, attribute: str) -> Any:
        if attribute.startswith("_"):
            raise AttributeError(attribute)
        if self._model is None:
            self._model = self._load()
        return getattr(self._model, attribute)


def signature(activity: Activity) -> dict[str, Any] | None:
    """What a call reads of ``activity`` (its parameters with their defaults, its outputs) as
    JSON data; None when a default is not a plain JSON value."""
    parameters = [[p.name, p.has_default, p.default if p.has_default else None] for p in activity.parameters]
    if not plain(parameters):
        return None
    return {"parameters": parameters, "outputs": [p.name for p in activity.outputs]}


def planned(name: str, data: dict[str, Any], load: Callable[[], Activity]) -> PlanActivity:
    """The ``PlanActivity`` of ``signature``'s ``data`` (ValueError when it is not that)."""
    parameters, outputs = data["parameters"], data["outputs"]
    if not set(map(type, outputs)) <= _TEXT or not all(len(p) == 3 and p[0].__class__ is str for p in parameters):
        raise ValueError("a plan signature is not what a plan holds")
    return PlanActivity(name, load, [PlanParameter(*p) for p in parameters], map(PlanParameter, outputs))


def _code_fingerprint() -> str:
    """actgen's version and the size and time of every module that loads, checks, compiles or
    runs an activity: an edit to any of them misses, even at the same version."""
    global _fingerprint
    if _fingerprint is None:
        package = Path(__file__).resolve().parents[1]
        modules = [*package.glob("*.py"), package / "cli" / "simulate.py", package / "cli" / "simulate_plan.py"]
        for folder in ("loaders", "model", "semantics"):
            modules += package.glob(f"{folder}/*.py")
        _fingerprint = code_stamp([__version__, str(FORM)], modules, package)
    return _fingerprint


def plan_key(files: Iterable[tuple[str, bytes]], activity: str | None, limit: int) -> str:
    """The key of the plan for running ``activity`` (None: the one ``simulate`` chooses) of the
    library made of ``files`` (path and bytes, in load order) under the model size ``limit``."""
    digest = blake2b(digest_size=20)
    digest.update(f"{_code_fingerprint()}\0{activity!r}\0{limit}\0".encode())
    for path, data in files:
        digest.update(f"{path}\0{len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()


def plain(value: Any, depth: int = 0) -> bool:
    """Whether ``value`` comes back from JSON as itself (same types, same value)."""
    if value is None or value.__class__ in (bool, int, str):
        return True
    if value.__class__ is float:
        return isfinite(value)
    if depth > 50:
        return False
    if value.__class__ is list:
        return all(plain(v, depth + 1) for v in value)
    if value.__class__ is dict:
        return all(k.__class__ is str and plain(v, depth + 1) for k, v in value.items())
    return False


def encode(form: CompiledActivity, activity: Activity) -> dict[str, Any] | None:
    """The plan of ``form`` (compiled from ``activity``) as JSON data; None for a shape plans
    do not keep (arguments that are not plain JSON). Columns hold what every
    node and edge has; the rest (pins, arguments, guards, ...) is kept only where a node or edge
    has it, under its number."""
    nodes, edges = form.nodes, form.edges
    extra: dict[str, dict[str, Any]] = {}
    into, durations = [], []
    for n in nodes:
        groups = n.groups
        if len(groups) == 1 and groups[0].pin is None and groups[0].weight == 1 and len(groups[0].edges) == 1:
            into.append(groups[0].edges[0])
        else:
            into.append(-1)
            extra.setdefault("groups", {})[str(n.index)] = [[g.pin, g.weight, *g.edges] for g in groups]
        duration = n.duration if n.duration.__class__ is float else activity.nodes[n.index].duration
        if not (duration.__class__ is str or (duration.__class__ is float and isfinite(duration))):
            return None
        durations.append(duration)
        for name, value in _node_extras(n):
            if not plain(value):
                return None
            extra.setdefault(name, {})[str(n.index)] = value
    plain_edge = [None, None, False, 1, None, None]
    for e in edges:
        row = [e.source_pin, e.target_pin, e.is_else, e.weight, e.param, e.output]
        if row != plain_edge:
            extra.setdefault("edge", {})[str(e.index)] = row
        if e.guard is not None:
            extra.setdefault("guard", {})[str(e.index)] = activity.edges[e.index].guard
    return {
        "id": [n.id for n in nodes],
        "kind": [n.kind.value for n in nodes],
        "lane": [n.lane for n in nodes],
        "sequential": [n.sequential for n in nodes],
        "op": [n.op for n in nodes],
        "duration": durations,
        "into": into,
        "outgoing": [list(n.outgoing) for n in nodes],
        "source": [e.source for e in edges],
        "target": [e.target for e in edges],
        "extra": extra,
        "starts": [form.param_edges, form.roots, form.root_accepts, form.single_action],
    }


def _node_extras(node: CNode) -> Iterable[tuple[str, Any]]:
    """What only some nodes have, as (name, plain value) pairs."""
    if node.behavior is not None:
        yield "behavior", node.behavior
    if node.signal is not None:
        yield "signal", node.signal
    if node.literal_args:
        yield "literal_args", dict(node.literal_args)
    if node.param_args:
        yield "param_args", dict(node.param_args)
    if node.pins:
        yield "pins", list(node.pins)
    if node.decision_input is not None or node.decision_name is not None:
        yield "decision", [node.decision_input, node.decision_name]
    if node.label != node.id:
        yield "label", node.label


_NONE = type(None)
_TEXT, _MAYBE = {str}, {str, _NONE}


def _column(data: dict[str, Any], name: str, count: int, types: set[type]) -> list[Any]:
    """Column ``name``: a list of ``count`` values, each of one of ``types`` (else ValueError)."""
    column = data[name]
    if column.__class__ is not list or len(column) != count or not set(map(type, column)) <= types:
        raise ValueError(f"plan column {name!r} is not what a plan holds")
    return column


def _numbers(values: Iterable[Any], low: int, high: int) -> None:
    """Every value an ``int`` in ``low..high-1`` (node and edge numbers), else ValueError."""
    values = list(values)
    if values and (not set(map(type, values)) <= {int} or min(values) < low or max(values) >= high):
        raise ValueError("a node or edge number out of range")


def decode(data: dict[str, Any], activity: PlanActivity) -> CompiledActivity:
    """The compiled form a plan describes; ValueError, KeyError, TypeError or IndexError for one
    that does not decode into exactly what ``encode`` writes (``loaders.cache.CORRUPT``)."""
    count = len(data["id"])
    ids, lanes = _column(data, "id", count, _TEXT), _column(data, "lane", count, _MAYBE)
    kinds = [NODE_KINDS[k] for k in _column(data, "kind", count, _TEXT)]
    sequential, ops = _column(data, "sequential", count, {bool}), _column(data, "op", count, _MAYBE)
    durations = [d if d.__class__ is float else duration_of(d) for d in _column(data, "duration", count, {float, str})]
    edges = _edges(data, count)
    into = _column(data, "into", count, {int})
    _numbers(into, -1, len(edges))
    outgoing = list(map(tuple, _column(data, "outgoing", count, {list})))
    _numbers(chain.from_iterable(outgoing), 0, len(edges))
    none, any_input, builtin = _NO_ARGS, ANY_INPUT_KINDS, BUILTINS.get
    nodes = [
        CNode(n, i, kind, lane, seq, op, builtin(op) if kind is _ACTION and op else None, None, None, none, none,
              duration, (), (InputGroup(None, (edge,)),) if edge >= 0 else (), out, None, None, i,
              kind in any_input if kind is not _ACTION else False, kind is _ACCEPT)
        for n, (i, kind, lane, seq, op, duration, edge, out)
        in enumerate(zip(ids, kinds, lanes, sequential, ops, durations, into, outgoing))
    ]  # fmt: skip
    _node_extra(nodes, data["extra"], len(edges))
    for node in nodes:  # as compiled._node sets it, from the node's final builtin, duration and lane
        if node.builtin is not None:
            node.instant = node.duration == 0.0 and (node.lane is None or not node.sequential)
    form = CompiledActivity(activity=activity, nodes=nodes, edges=edges)  # type: ignore[arg-type]
    param_edges, roots, accepts, single = data["starts"]
    for numbers, high in ((param_edges, len(edges)), (roots, count), (accepts, count)):
        _numbers(numbers, 0, high)
    form.param_edges, form.roots, form.root_accepts = list(param_edges), list(roots), list(accepts)
    form.single_action = bool(single)
    return form


def _entries(extra: dict[str, Any], name: str, count: int, types: set[type]) -> list[tuple[int, Any]]:
    """The (number, value) entries of ``extra[name]``: numbers below ``count``, values of ``types``."""
    entries = extra.get(name, {})
    if entries.__class__ is not dict or not set(map(type, entries.values())) <= types:
        raise ValueError(f"plan entries {name!r} are not what a plan holds")
    numbers = [int(k) if k.isdigit() else -1 for k in entries]
    _numbers(numbers, 0, count)
    return list(zip(numbers, entries.values()))


def _node_extra(nodes: list[CNode], extra: dict[str, Any], edge_count: int) -> None:
    """What only some nodes have (``_node_extras``), put onto their nodes."""
    count = len(nodes)
    for name in ("behavior", "signal", "label"):
        for number, value in _entries(extra, name, count, _TEXT):
            setattr(nodes[number], name, value)
    for name, kind in (("literal_args", None), ("param_args", str)):
        for number, value in _entries(extra, name, count, {dict}):
            setattr(nodes[number], name, _args(value, kind))
    for number, value in _entries(extra, "pins", count, {list}):
        if not set(map(type, value)) <= _TEXT:
            raise ValueError("plan pins are not what a plan holds")
        nodes[number].pins = tuple(value)
    for number, (edge, name) in _entries(extra, "decision", count, {list}):
        _numbers([edge] if edge is not None else [], 0, edge_count)
        if name.__class__ not in _MAYBE:
            raise ValueError("a plan decision is not what a plan holds")
        nodes[number].decision_input, nodes[number].decision_name = edge, name
    for number, groups in _entries(extra, "groups", count, {list}):
        nodes[number].groups = _groups(groups, edge_count)


def _args(args: dict[str, Any], kind: type | None) -> Any:
    if not set(map(type, args)) <= _TEXT or (kind is not None and not set(map(type, args.values())) <= {kind}):
        raise ValueError("plan arguments are not what a plan holds")
    return args or _NO_ARGS


def _groups(node_groups: list[Any], edge_count: int) -> tuple[InputGroup, ...]:
    groups = []
    for group in node_groups:
        pin, weight, *numbers = group
        if not numbers or pin.__class__ not in _MAYBE or weight.__class__ is not int or weight < 1:
            raise ValueError("a plan input group is not what a plan holds")
        _numbers(numbers, 0, edge_count)
        groups.append(InputGroup(pin, tuple(numbers), weight))
    return tuple(groups)


def _edges(data: dict[str, Any], node_count: int) -> list[CEdge]:
    """The compiled edges: ends from the columns, anything else from the extras."""
    sources, targets = data["source"], data["target"]
    count = len(sources)
    _numbers(_column(data, "source", count, {int}), -1, node_count)
    _numbers(_column(data, "target", count, {int}), -1, node_count)
    edges = [CEdge(n, s, t, None, None, None, False, 1, None, None) for n, (s, t) in enumerate(zip(sources, targets))]
    extra = data["extra"]
    for number, row in _entries(extra, "edge", count, {list}):
        source_pin, target_pin, is_else, weight, param, output = row
        if not {*map(type, (source_pin, target_pin, param, output))} <= _MAYBE or is_else.__class__ is not bool:
            raise ValueError("a plan edge is not what a plan holds")
        if weight.__class__ is not int or weight < 1:
            raise ValueError("a plan edge weight is not what a plan holds")
        edge = edges[number]
        edge.source_pin, edge.target_pin, edge.is_else, edge.weight, edge.param, edge.output = row
    for number, text in _entries(extra, "guard", count, _TEXT):
        edge = edges[number]
        edge.guard = parse(text)  # parsed before, when the plan was made (never evaluated here)
        edge.test = compile_expr(edge.guard)
    return edges
