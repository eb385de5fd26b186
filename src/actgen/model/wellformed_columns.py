"""That a well-formedness check has nothing to report, decided over an activity's columns.

Most activities of a big library are plain: every node in a declared lane, every action with its
operation, no guard, written in flow order. Each check of ``wellformed`` asks its verdict here
first: a few passes in C over the columns (``Activity.node_column``, ``kinds``, ``edge_ends``),
which the loader's column path holds before any node or edge record exists (``Columns``), so a
plain activity is checked without one being made. A verdict is only ever "nothing to report";
anything else, and every message, is the check's own per-record walk.
"""

from __future__ import annotations

from itertools import compress, repeat
from operator import is_, lt

from actgen.model.elements import Activity, NodeKind

MAX_DURATION_S = 1e6  # about 11.6 days: a node's nominal time; NaN, Inf and 1e400 are refused


def node_to_node(activity: Activity) -> bool:
    """Whether every edge joins two nodes with no source pin, no end a ``$name`` (decided in C):
    what ``check_edges`` passes over without a look."""
    sources, targets = activity.edge_ends
    if None in sources or None in targets or any(activity.edge_column("source_pin")):
        return False
    return "\n$" not in "\n" + "\n".join(activity.index_of)  # both ends are node ids: none starts with '$'


_DURATION_TYPES = frozenset({float, str, type(None)})
_ZERO, _MAX = 0.0, float(MAX_DURATION_S)
# the field each kind cannot do without (``check_node_fields`` reports a node lacking it)
REQUIRED_FIELD = {NodeKind.ACTION: "op", NodeKind.CALL: "behavior", NodeKind.SEND: "signal", NodeKind.ACCEPT: "signal"}
_NONE: list[int] = []


def plain_fields(activity: Activity) -> bool:
    """Whether ``check_node_fields`` has nothing to report, decided over columns (in C): each
    kind's required field given, every number duration a float in range, no arguments."""
    where = activity.kind_positions
    for kind, field in REQUIRED_FIELD.items():
        found = where.get(kind)
        if found and not all(map(activity.node_column(field).__getitem__, found)):
            return False
    durations = activity.node_column("duration")
    types = set(map(type, durations))
    if not _DURATION_TYPES.issuperset(types):
        return False
    if float in types:
        numbers = list(compress(durations, map(is_, map(type, durations), repeat(float))))
        if not all(map(_ZERO.__le__, numbers)) or not all(map(_MAX.__ge__, numbers)):  # (NaN fails both)
            return False
    return activity.all_empty("args")


def in_flow_order(activity: Activity, roots: list[int], finals: list[int]) -> tuple[bool, bool]:
    """(every node reached, every node can finish), when it shows without a walk: a model written
    in flow order, where each node but a root has an edge from an earlier node and each but a
    final an edge to a later one (by induction over the positions: all reached, all finish).
    Found in C, one comparison per edge; (False, False) when an edge end is not a node."""
    sources, targets = activity.edge_ends
    if None in sources or None in targets:
        return False, False
    forward = list(map(lt, sources, targets))
    count = activity.node_count
    reached = set(compress(targets, forward))
    reached.update(roots)
    finishing = set(compress(sources, forward))
    finishing.update(finals)
    return len(reached) == count, len(finishing) == count


def reached_in_flow_order(activity: Activity) -> bool:
    """Whether ``check_reachability`` finds every node reached and able to finish in flow order
    (``in_flow_order``) with a final node, seen from the columns: ids unique (a position is its
    id's), no accept node (its own rule for roots)."""
    where = activity.kind_positions
    if len(activity.index_of) < activity.node_count or NodeKind.ACCEPT in where:
        return False
    finals = where.get(NodeKind.FINAL, _NONE) + where.get(NodeKind.FLOW_FINAL, _NONE)
    roots = where.get(NodeKind.INITIAL, _NONE)
    return bool(roots and finals) and all(in_flow_order(activity, roots, finals))


def arities_hold(activity: Activity) -> bool:
    """Whether ``check_arity`` has nothing to report, looking at the control nodes alone (ids
    unique, so a node's position is its id's): forks fan out, joins in, no edge into an initial
    node or out of a final one. Edges counted per control node (``list.count``, in C)."""
    if len(activity.index_of) < activity.node_count:
        return False
    where = activity.kind_positions
    sources, targets = activity.edge_ends
    out_of, into = sources.count, targets.count
    if any(out_of(node) < 2 for node in where.get(NodeKind.FORK, _NONE)):
        return False
    if any(into(node) < 2 for node in where.get(NodeKind.JOIN, _NONE)):
        return False
    if any(map(into, where.get(NodeKind.INITIAL, _NONE))):
        return False
    return not any(map(out_of, where.get(NodeKind.FINAL, _NONE) + where.get(NodeKind.FLOW_FINAL, _NONE)))


def no_guards(activity: Activity) -> bool:
    """No edge has a guard (decided in C): what most of a big model is."""
    guards = activity.edge_column("guard")
    return guards.count(None) == len(guards)
