"""Which skill parameter each robot motion of a skill goes to, in the order the skill moves.

A recipe gives a skill's poses as parameters; the skill passes them down (arguments, object
flows, composite skills' parts) to the motion primitives. Checks of the motion itself (the
straight line of a ``move_lin`` between the pose before it and its target) need that mapping:
here it is read from the activities once, so the wrist check names the recipe's own JSON path.
A value passed through ``pose_in_frame``/``path_in_frame`` (``frame * local``) is marked
``framed``: it is given in a localised part's frame, and where it lands depends on where the part
is found.
"""

from __future__ import annotations

from dataclasses import dataclass

from actgen.library import Library
from actgen.model.elements import Activity, EdgeKind, Node, NodeKind

# motion primitive -> (kind, the parameter holding where it goes)
MOTIONS = {"move_ptp": ("ptp", "target"), "move_lin": ("lin", "target"), "follow_path": ("path", "path")}
FRAME_OPS = frozenset({"pose_in_frame", "path_in_frame"})  # frame * local: the local value in a found frame
MAX_DEPTH = 16


@dataclass(frozen=True)
class Motion:
    """One motion of a skill: ``ptp``, ``lin`` (straight line from the pose before) or ``path``."""

    kind: str
    primitive: str  # move_ptp, move_lin, follow_path
    parameter: str  # the skill's parameter whose value the motion goes to
    framed: bool  # the value is in a localised part's frame


def skill_motions(library: Library, activity: Activity, depth: int = 0) -> list[Motion]:
    """The motions of ``activity`` in control-flow order, each traced to one of its parameters;
    motions whose target is not a parameter (a literal, another node's result) are left out."""
    found: list[Motion] = []
    if depth > MAX_DEPTH:
        return found
    if depth == 0 and activity.name in MOTIONS:  # a motion primitive called directly (a multi-robot step)
        kind, pin = MOTIONS[activity.name]
        return [Motion(kind, activity.name, pin, False)]
    for node in _control_order(activity):
        callee = library.callee(node)
        if callee is None:
            continue
        if callee.name in MOTIONS:
            kind, pin = MOTIONS[callee.name]
            source = _source(activity, node, pin)
            if source is not None:
                found.append(Motion(kind, callee.name, *source))
        elif callee.calls():
            for inner in skill_motions(library, callee, depth + 1):
                source = _source(activity, node, inner.parameter)
                if source is not None:
                    found.append(Motion(inner.kind, inner.primitive, source[0], source[1] or inner.framed))
    return found


def _control_order(activity: Activity) -> list[Node]:
    """Call nodes in the order control reaches them from the initial node (depth first)."""
    seen: set[str] = set()
    order: list[Node] = []
    stack = [n.id for n in reversed(activity.nodes) if n.kind is NodeKind.INITIAL]
    while stack:
        node_id = stack.pop()
        if node_id in seen or node_id not in activity.node_map:
            continue
        seen.add(node_id)
        node = activity.node(node_id)
        if node.kind is NodeKind.CALL:
            order.append(node)
        nexts = [e.target for e in activity.outgoing(node_id) if e.kind is EdgeKind.CONTROL]
        stack.extend(reversed(nexts))
    return order


def _source(activity: Activity, node: Node, pin: str) -> tuple[str, bool] | None:
    """The parameter of ``activity`` feeding ``pin`` of ``node`` (an argument ``$name``, an object
    flow from it, or one through a frame operation), and whether it went through a frame."""
    arg = node.args.get(pin)
    if isinstance(arg, str) and arg.startswith("$"):
        return arg[1:], False
    for edge in activity.incoming(node.id):
        if edge.kind is not EdgeKind.OBJECT or edge.target_pin != pin:
            continue
        if edge.source.startswith("$"):
            return edge.source[1:], False
        feeder = activity.node_map.get(edge.source)
        local = feeder.args.get("local") if feeder is not None and feeder.behavior in FRAME_OPS else None
        if isinstance(local, str) and local.startswith("$"):
            return local[1:], True
    return None
