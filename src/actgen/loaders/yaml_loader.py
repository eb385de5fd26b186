"""The YAML model shape (a contract other tools write against) turned into the metamodel.

Top-level keys: activity, layer, doc, parameters, outputs, lanes, nodes, flow, edges. A file holds
one activity or a list under ``activities:``. Every problem of a file is collected, each with its
line, before anything is returned.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from itertools import islice
from typing import TYPE_CHECKING, Any

from actgen.errors import Diagnostic, SourceLocation
from actgen.loaders.base import LoadResult
from actgen.loaders.yaml_columns import (
    PlainEdges,
    all_plain,
    chain_edges,
    is_node_id,
    joined_edges,
    listed,
    plain_edges,
    plain_nodes,
)
from actgen.loaders.yaml_json import json_tree
from actgen.loaders.yaml_keys import (
    ACTIVITY_KEYS,
    EDGE_KEYS,
    ID_PATTERN,
    LANE_KEYS,
    NAME_PATTERN,
    NODE_KEYS,
    PARAMETER_KEYS,
    PIN_KEYS,
    PLAIN_NODE_KEYS,
    TEXT_NODE_KEYS,
    TEXT_TYPES,
    describe_kind,
    endpoint,
    guard_text,
    is_number,
)
from actgen.loaders.yaml_tree import YamlTreeError, YList, YMap, load_tree, located, plain, read_text, single_name
from actgen.model.elements import NODE_KINDS, Activity, Edge, EdgeKind, Lane, Layer, Node, NodeKind, Parameter, Pin
from actgen.model.wellformed import MAX_DURATION_S

if TYPE_CHECKING:
    from actgen.model.elements import Columns

_NODE_KEY_SET = frozenset(NODE_KEYS)
_EDGE_KEY_SET = frozenset(EDGE_KEYS)
_NEW_NODE, _NEW_EDGE, _NEW_LOCATION = Node.build, Edge.build, SourceLocation.build  # the records' fast builders
_CONTROL = EdgeKind.CONTROL
_ID_MATCH = ID_PATTERN.match


class _Shape:
    """Reads one file's tree; problems go to ``self.diagnostics`` instead of stopping the read."""

    def __init__(self, path: str):
        self.path = path
        self.diagnostics: list[Diagnostic] = []
        self.locations: dict[int | None, SourceLocation] = {}  # one per line: elements on a line share it

    def loc(self, line: int | None) -> SourceLocation:
        found = self.locations.get(line)
        if found is None:
            found = self.locations[line] = _NEW_LOCATION(self.path, line)
        return found

    def error(self, code: str, message: str, line: int | None, element: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(code, message, self.loc(line), element))

    def keys(self, data: YMap, allowed: Iterable[str], what: str, element: str | None) -> None:
        allowed = tuple(allowed)
        for key in data:
            if key not in allowed:
                self.error(
                    "unknown-key",
                    f"unknown key {key!r} in {what}; allowed keys: {', '.join(allowed)}",
                    data.line_of(key),
                    element,
                )

    def mapping(self, value: Any, what: str, line: int, element: str | None = None) -> YMap | None:
        if isinstance(value, YMap):
            return value
        if value.__class__ is dict:  # a one-line item read in bulk: every key on the item's line
            return located(value, line)
        self.error("bad-value", f"{what} must be a mapping, got {describe_kind(value)}", line, element)
        return None

    def sequence(self, value: Any, what: str, line: int, element: str | None = None) -> YList:
        if value is None:
            return YList()
        if isinstance(value, YList):
            return value
        self.error("bad-value", f"{what} must be a list, got {describe_kind(value)}", line, element)
        return YList()

    def string(
        self, data: YMap, key: str, element: str | None, required: bool = False, pattern: re.Pattern | None = None
    ) -> str | None:
        value = data.get(key)
        if value.__class__ is str and pattern is None:  # the common case, first
            return value
        if value is None:
            if required:
                self.error("missing-key", f"missing required key {key!r}", data.line, element)
            return None
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            self.error("bad-value", f"{key!r} must be a string, got {describe_kind(value)}", data.line_of(key), element)
            return None
        text = str(value)
        if pattern is not None and not pattern.match(text):
            self.error(
                "bad-name",
                f"{key!r} value {text!r} is not a valid name (letters, digits, '_' and '-')",
                data.line_of(key),
                element,
            )
            return None
        return text

    def range(self, data: YMap, element: str | None) -> tuple[float, float] | None:
        """``range: [low, high]``: two numbers, low <= high (the values a number may take)."""
        value = data.get("range")
        if value is None:
            return None
        bounds = list(value) if isinstance(value, YList) else None
        if bounds is None or len(bounds) != 2 or not all(is_number(b) for b in bounds) or bounds[0] > bounds[1]:
            self.error(
                "bad-value",
                f"'range' must be [low, high], two numbers with low <= high, got {value!r}",
                data.line_of("range"),
                element,
            )
            return None
        return (bounds[0], bounds[1])

    # --- activity -----------------------------------------------------------------------------

    def activity(self, data: YMap) -> Activity | None:
        before = len(self.diagnostics)
        name = self.string(data, "activity", None, required=True)
        self.keys(data, ACTIVITY_KEYS, f"activity {name!r}" if name else "activity", name)
        layer = self.layer(data, name)
        doc = self.string(data, "doc", name) or ""
        parameters = tuple(self.parameters(data, "parameters", name, allow_default=True))
        outputs = tuple(self.parameters(data, "outputs", name, allow_default=False))
        lanes = tuple(self.lanes(data, name))
        nodes = self.nodes(data, name)
        edges = joined_edges(self.flow(data, name), self.edges(data, name))
        if name is None or layer is None or len(self.diagnostics) > before:
            return None  # graph checks on a half-read activity would only add noise
        return Activity(
            name=name,
            layer=layer,
            doc=doc,
            parameters=parameters,
            outputs=outputs,
            lanes=lanes,
            nodes=nodes,
            edges=edges,
            loc=self.loc(data.line_of("activity")),
        )

    def layer(self, data: YMap, element: str | None) -> Layer | None:
        text = self.string(data, "layer", element, required=True)
        if text is None:
            return None
        try:
            return Layer(text)
        except ValueError:
            self.error(
                "bad-value",
                f"unknown layer {text!r}; known layers: {', '.join(layer.value for layer in Layer)}",
                data.line_of("layer"),
                element,
            )
            return None

    def parameters(self, data: YMap, key: str, element: str | None, allow_default: bool) -> Iterable[Parameter]:
        items = self.sequence(data.get(key), key, data.line_of(key), element)
        for index, item in enumerate(items):
            line = items.line_of(index)
            if isinstance(item, str):
                item = single_name(item, line)
            entry = self.mapping(item, f"an entry of {key!r}", line, element)
            if entry is None:
                continue
            allowed = PARAMETER_KEYS if allow_default else tuple(k for k in PARAMETER_KEYS if k != "default")
            self.keys(entry, allowed, f"{key} entry", element)
            pname = self.string(entry, "name", element, required=True, pattern=NAME_PATTERN)
            if pname is None:
                continue
            yield Parameter(
                name=pname,
                type=self.string(entry, "type", pname) or "any",
                default=entry.get("default"),
                has_default="default" in entry,
                unit=self.string(entry, "unit", pname),
                range=self.range(entry, pname),
                doc=self.string(entry, "doc", pname) or "",
                loc=self.loc(line),
            )

    def lanes(self, data: YMap, element: str | None) -> Iterable[Lane]:
        items = self.sequence(data.get("lanes"), "lanes", data.line_of("lanes"), element)
        for index, item in enumerate(items):
            line = items.line_of(index)
            if isinstance(item, str):
                yield Lane(name=item, loc=self.loc(line))
                continue
            entry = self.mapping(item, "a lane", line, element)
            if entry is None:
                continue
            self.keys(entry, LANE_KEYS, "lane", element)
            lname = self.string(entry, "name", element, required=True)
            concurrent = entry.get("concurrent", False)
            if not isinstance(concurrent, bool):
                self.error("bad-value", "'concurrent' must be true or false", entry.line_of("concurrent"), lname)
                concurrent = False
            if lname is not None:
                yield Lane(
                    name=lname, concurrent=concurrent, doc=self.string(entry, "doc", lname) or "", loc=self.loc(line)
                )

    def nodes(self, data: YMap, element: str | None) -> list[Node] | Columns:
        """The nodes: as columns when every one is plain (``plain_nodes``); else one of text values
        only is built here, any other by ``checked_node``, with every check and its message."""
        items = self.sequence(data.get("nodes"), "nodes", data.line_of("nodes"), element)
        built = plain_nodes(items, self.path) if all_plain(items) else None  # one-line items only: columns
        if built is not None:
            return built
        items = listed(items)  # (a big run's columns the column path refused: its dicts)
        found: list[Node] = []
        append, locations, path, lines = found.append, self.locations, self.path, items.item_lines
        for index, entry in enumerate(items):
            items[index] = None  # the tree is read once: each entry is freed as its node is built
            if entry.__class__ is dict:  # a one-line item read in bulk (load_tree's plain_items)
                line = lines[index]
            else:
                if entry.__class__ is not YMap:
                    entry = self.mapping(entry, "a node", items.line_of(index), element)
                    if entry is None:
                        continue
                line = entry.line
            get = entry.get
            kind_text, node_id, duration = get("kind"), get("id"), get("duration")
            texts = tuple(map(get, TEXT_NODE_KEYS))  # name, lane, behavior, op, signal, decision_input, doc
            kind = NODE_KINDS.get(kind_text) if kind_text.__class__ is str else None
            if (
                kind is None
                or node_id.__class__ is not str
                or not PLAIN_NODE_KEYS.issuperset(entry)
                or not TEXT_TYPES.issuperset(map(type, texts))
                or not _ID_MATCH(node_id)
                or (duration is not None and duration.__class__ is not float)
            ):
                node = self.checked_node(located(entry, line) if entry.__class__ is dict else entry)
                if node is not None:
                    append(node)
                continue
            name, lane, behavior, op, signal, decision_input, doc = texts
            loc = locations.get(line)
            if loc is None:
                loc = locations[line] = _NEW_LOCATION(path, line)
            append(_NEW_NODE(
                node_id, kind, name or "", lane, behavior, op, {}, duration, signal, (), decision_input, doc or "", loc
            ))  # fmt: skip
        return found

    def checked_node(self, entry: YMap) -> Node | None:
        node_id = self.string(entry, "id", None, required=True, pattern=ID_PATTERN)
        if not _NODE_KEY_SET.issuperset(entry):
            self.keys(entry, NODE_KEYS, f"node {node_id!r}" if node_id else "node", node_id)
        kind_text = entry.get("kind")
        kind = NODE_KINDS.get(kind_text) if kind_text.__class__ is str else None
        if kind is None:
            kind_text = self.string(entry, "kind", node_id, required=True)
            if kind_text is not None:
                kind = NODE_KINDS.get(kind_text)
                if kind is None:
                    self.error(
                        "unknown-kind",
                        f"unknown node kind {kind_text!r}; known kinds: {', '.join(k.value for k in NodeKind)}",
                        entry.line_of("kind"),
                        node_id,
                    )
        args = entry.get("args") or YMap()
        if not isinstance(args, dict):
            self.error(
                "bad-value", f"'args' must be a mapping, got {describe_kind(args)}", entry.line_of("args"), node_id
            )
            args = {}
        duration = self.duration(entry, node_id)
        if node_id is None or kind is None:
            return None
        text = self.text
        return _NEW_NODE(
            node_id,
            kind,
            text(entry, "name", node_id) or "",
            text(entry, "lane", node_id),
            text(entry, "behavior", node_id),
            text(entry, "op", node_id),
            plain(args) if args else {},
            float(duration) if isinstance(duration, (int, float)) else duration,
            text(entry, "signal", node_id),
            tuple(self.pins(entry, node_id)) if "outputs" in entry else (),
            text(entry, "decision_input", node_id),
            text(entry, "doc", node_id) or "",
            self.loc(entry.line),
        )

    def duration(self, entry: YMap, node_id: str | None) -> Any:
        """``duration``: a number of seconds or an expression (None, reported, otherwise)."""
        duration = entry.get("duration")
        if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float, str))):
            self.error(
                "bad-value",
                "'duration' must be a number of seconds or an expression",
                entry.line_of("duration"),
                node_id,
            )
            return None
        if isinstance(duration, int) and abs(duration) > MAX_DURATION_S:  # float() of 401 digits overflows
            self.error(
                "bad-duration",
                f"duration {str(duration)[:24]}... is not a number of seconds in 0..{MAX_DURATION_S:g}",
                entry.line_of("duration"),
                node_id,
            )
            return None
        return duration

    def text(self, data: YMap, key: str, element: str | None) -> str | None:
        """``string`` for an optional key, the common cases (absent, a string) without a call."""
        value = data.get(key)
        if value is None or value.__class__ is str:
            return value
        return self.string(data, key, element)

    def pins(self, entry: YMap, node_id: str) -> Iterable[Pin]:
        items = self.sequence(entry.get("outputs"), "outputs", entry.line_of("outputs"), node_id)
        for index, item in enumerate(items):
            line = items.line_of(index)
            if isinstance(item, str):
                item = single_name(item, line)
            pin = self.mapping(item, "an output pin", line, node_id)
            if pin is None:
                continue
            self.keys(pin, PIN_KEYS, "output pin", node_id)
            name = self.string(pin, "name", node_id, required=True, pattern=NAME_PATTERN)
            if name is not None:
                yield Pin(
                    name=name,
                    type=self.string(pin, "type", node_id) or "any",
                    range=self.range(pin, node_id),
                    loc=self.loc(line),
                )

    def flow(self, data: YMap, element: str | None) -> list[Edge] | PlainEdges:
        """The edges of ``flow``: kept as columns (``PlainEdges``) while every chain is node ids."""
        items = self.sequence(data.get("flow"), "flow", data.line_of("flow"), element)
        chains = [items] if not any(isinstance(i, YList) for i in items) else items
        found: list[Edge] = []
        plain = PlainEdges()
        append, locations, path = found.append, self.locations, self.path
        for chain_index, chain in enumerate(chains):
            chain_line = items.line_of(chain_index) if chains is items else items.line
            if not isinstance(chain, YList):
                self.error(
                    "bad-value", "'flow' must be a list of node ids, or a list of such lists", chain_line, element
                )
                continue
            lines = chain.item_lines  # YList.line_of, without a call per edge
            if len(lines) < len(chain):
                lines = [chain.line_of(index) for index in range(len(chain))]
            if chain_edges(chain, locations, path, lines, plain):
                continue
            found.extend(plain.records())  # the chains before this one, in order
            plain = PlainEdges()
            for source, target, line in zip(chain, islice(chain, 1, None), lines):
                if not isinstance(source, str) or not isinstance(target, str):
                    self.error("bad-value", "'flow' entries must be node ids", line, element)
                    continue
                loc = locations.get(line)
                if loc is None:
                    loc = locations[line] = _NEW_LOCATION(path, line)
                append(_NEW_EDGE(source, target, None, None, None, 1, _CONTROL, "", loc))
        if not found:
            return plain
        found.extend(plain.records())
        return found

    def edges(self, data: YMap, element: str | None) -> list[Edge] | PlainEdges:
        items = self.sequence(data.get("edges"), "edges", data.line_of("edges"), element)
        built = plain_edges(items, self.path) if all_plain(items) else None
        if built is not None:
            return built
        items = listed(items)
        found: list[Edge] = []
        append, locations, path, lines = found.append, self.locations, self.path, items.item_lines
        for index, entry in enumerate(items):
            items[index] = None  # freed as its edge is built
            if entry.__class__ is dict:  # a one-line item read in bulk (load_tree's plain_items)
                line = lines[index]
            else:
                if entry.__class__ is not YMap:
                    entry = self.mapping(entry, "an edge", items.line_of(index), element)
                    if entry is None:
                        continue
                line = entry.line
            source, target = entry.get("from"), entry.get("to")
            if len(entry) == 2 and is_node_id(source) and is_node_id(target):  # node to node: as checked_edge finds it
                loc = locations.get(line)
                if loc is None:
                    loc = locations[line] = _NEW_LOCATION(path, line)
                append(_NEW_EDGE(source, target, None, None, None, 1, _CONTROL, "", loc))
                continue
            edge = self.checked_edge(located(entry, line) if entry.__class__ is dict else entry, element)
            if edge is not None:
                append(edge)
        return found

    def checked_edge(self, entry: YMap, element: str | None) -> Edge | None:
        if not _EDGE_KEY_SET.issuperset(entry):
            self.keys(entry, EDGE_KEYS, "edge", element)
        source = self.string(entry, "from", element, required=True)
        target = self.string(entry, "to", element, required=True)
        guard = entry.get("guard")
        if guard is not None and not isinstance(guard, (str, bool, int, float)):
            self.error("bad-value", "'guard' must be an expression string", entry.line_of("guard"), element)
            guard = None
        weight = entry.get("weight", 1)
        if weight.__class__ is not int or weight < 1:
            self.error("bad-value", "'weight' must be a whole number of at least 1", entry.line_of("weight"), element)
            weight = 1
        if source is None or target is None:
            return None
        source_node, source_pin = endpoint(source)
        target_node, target_pin = endpoint(target)
        is_object = bool(source_pin or target_pin or source_node.startswith("$") or target_node.startswith("$"))
        return Edge(
            source_node,
            target_node,
            source_pin,
            target_pin,
            guard_text(guard),
            weight,
            EdgeKind.OBJECT if is_object else EdgeKind.CONTROL,
            self.text(entry, "name", element) or "",
            self.loc(entry.line),
        )


def load_yaml(path: str, data: bytes) -> LoadResult:
    """Load every activity in one YAML file; all problems come back as diagnostics. Indented JSON:
    by the C decoder (``yaml_json``), a file with a problem again the full way (each key's line)."""
    try:
        text = read_text(path, data)
        if (tree := json_tree(text)) is not None and not (result := _activities(path, tree)).diagnostics:
            return result
        tree = load_tree(path, text, plain_items=True)
    except YamlTreeError as exc:
        return LoadResult(activities=[], diagnostics=[exc.diagnostic])
    return _activities(path, tree)


def _activities(path: str, tree: Any) -> LoadResult:
    shape = _Shape(path)
    activities: list[Activity] = []
    if isinstance(tree, YMap) and "activities" in tree:
        if len(tree) > 1:
            extra = [k for k in tree if k != "activities"]
            shape.error(
                "unknown-key",
                f"a file with 'activities:' holds nothing else (found {', '.join(extra)})",
                tree.line_of(extra[0]),
            )
        items = shape.sequence(tree["activities"], "activities", tree.line_of("activities"))
        for index, item in enumerate(items):
            entry = shape.mapping(item, "an activity", items.line_of(index))
            if entry is not None:
                activities.extend(filter(None, [shape.activity(entry)]))  # (None for a refused one)
    elif isinstance(tree, YMap):
        activities.extend(filter(None, [shape.activity(tree)]))
    else:
        shape.error(
            "bad-value",
            f"a model file must be a mapping with 'activity:' or 'activities:', got {describe_kind(tree)}",
            1,
        )
    return LoadResult(activities=activities, diagnostics=shape.diagnostics)
