"""The records of one cached file as JSON and back (``actgen.loaders.cache``).

Lists, not dicts, for the many small records (a 100,000-node entry is read back in a tenth of the
time of its YAML), and a location of the entry's own file is its bare line number. Decoding checks
the shape as it goes: anything else raises ValueError, KeyError or TypeError, and the entry is
ignored.
"""

from __future__ import annotations

from actgen.errors import Diagnostic, Severity, SourceLocation
from actgen.model.elements import (
    NODE_KINDS,
    Activity,
    Edge,
    EdgeKind,
    Lane,
    Layer,
    Node,
    Parameter,
    Pin,
)

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any

_NEW_LOCATION = SourceLocation.build  # one per line of a big file: the records' fast builders
_EDGE_KINDS = {kind.value: kind for kind in EdgeKind}


class Codec:
    """Encodes and decodes the records of the file at ``path``; one location object per line."""

    def __init__(self, path: str):
        self.path = path
        self.locations: dict[Any, SourceLocation] = {}

    # --- locations -------------------------------------------------------------------------------

    def loc_data(self, loc: SourceLocation) -> int | list:
        if loc.file == self.path and loc.xmi_id is None and loc.line is not None:
            return loc.line
        return [loc.file, loc.line, loc.xmi_id]

    def loc(self, data: int | list) -> SourceLocation:
        key = data if data.__class__ is int else tuple(data)
        found = self.locations.get(key)
        if found is not None:
            return found
        if data.__class__ is int:
            found = _NEW_LOCATION(self.path, data)
        else:
            file, line, xmi_id = data
            if (
                not isinstance(file, str)
                or not (line is None or isinstance(line, int))
                or not (xmi_id is None or isinstance(xmi_id, str))
            ):
                raise TypeError("bad location")
            found = SourceLocation(file, line, xmi_id)
        self.locations[key] = found
        return found

    # --- activities ------------------------------------------------------------------------------

    def activity_data(self, activity: Activity) -> dict[str, Any]:
        loc = self.loc_data
        return {
            "name": activity.name,
            "layer": activity.layer.value,
            "doc": activity.doc,
            "loc": loc(activity.loc),
            "parameters": [self.parameter_data(p) for p in activity.parameters],
            "outputs": [self.parameter_data(p) for p in activity.outputs],
            "lanes": [[lane.name, lane.concurrent, lane.doc, loc(lane.loc)] for lane in activity.lanes],
            "nodes": [
                [
                    n.id,
                    n.kind.value,
                    n.name,
                    n.lane,
                    n.behavior,
                    n.op,
                    n.args,
                    n.duration,
                    n.signal,
                    [[p.name, p.type, p.range, loc(p.loc)] for p in n.outputs],
                    n.decision_input,
                    n.doc,
                    loc(n.loc),
                ]
                for n in activity.nodes
            ],
            "edges": [
                [e.source, e.target, e.source_pin, e.target_pin, e.guard, e.weight, e.kind.value, e.name, loc(e.loc)]
                for e in activity.edges
            ],
        }

    def parameter_data(self, p: Parameter) -> list:
        return [p.name, p.type, p.default, p.has_default, p.unit, p.range, p.doc, self.loc_data(p.loc)]

    def activity(self, data: dict[str, Any]) -> Activity:
        loc = self.loc
        parameters = tuple(self.parameter(p) for p in data["parameters"])
        outputs = tuple(self.parameter(p) for p in data["outputs"])
        lanes = tuple(Lane(name, concurrent, doc, loc(where)) for name, concurrent, doc, where in data["lanes"])
        node, edge, node_kinds, edge_kinds = Node.build, Edge.build, NODE_KINDS, _EDGE_KINDS  # KeyError: ignored
        nodes = tuple(
            node(
                node_id,
                node_kinds[kind],
                name,
                lane,
                behavior,
                op,
                _mapping(args),
                duration,
                signal,
                tuple(Pin(p_name, p_type, _range(p_range), loc(p_loc)) for p_name, p_type, p_range, p_loc in pins)
                if pins
                else (),
                decision_input,
                doc,
                loc(where),
            )
            for node_id, kind, name, lane, behavior, op, args, duration, signal, pins, decision_input, doc, where in (
                data["nodes"]
            )
        )
        edges = tuple(
            edge(source, target, source_pin, target_pin, guard, weight, edge_kinds[kind], name, loc(where))
            for source, target, source_pin, target_pin, guard, weight, kind, name, where in data["edges"]
        )
        return Activity(
            data["name"], Layer(data["layer"]), data["doc"], parameters, outputs, lanes, nodes, edges, loc(data["loc"])
        )

    def parameter(self, data: list) -> Parameter:
        name, kind, default, has_default, unit, bounds, doc, where = data
        return Parameter(name, kind, default, has_default, unit, _range(bounds), doc, self.loc(where))

    # --- diagnostics -----------------------------------------------------------------------------

    def diagnostic_data(self, d: Diagnostic) -> list:
        return [d.code, d.message, self.loc_data(d.location), d.element, d.severity.value, d.activity, d.hint]

    def diagnostic(self, data: list) -> Diagnostic:
        code, message, where, element, severity, activity, hint = data
        return Diagnostic(code, message, self.loc(where), element, Severity(severity), activity, hint)


def _range(value: Any) -> tuple[float, float] | None:
    if value is None:
        return None
    low, high = value
    return (low, high)


def _mapping(value: Any) -> dict:
    if not isinstance(value, dict):
        raise TypeError("args must be a mapping")
    return value
