"""A big model's runs of one-line nodes and edges built column by column, the checks made in C.

Most of a big model is nodes and edges of text values only, read in bulk as plain dicts
(``yaml_lines``). Checked and built one at a time they cost a dozen Python steps each (100,000
nodes: 0.3 s before any record exists). Here each key's values are taken as one column
(``map(dict.get, ...)``), each rule of the per-item path is checked once over a whole column (the
set of key names, the set of value types, one pattern over all ids joined), and the records are
made by ``map`` over the columns. Anything a rule would refuse returns None and the caller takes
the per-item path, which names each problem with its line: same records, same diagnostics.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from itertools import islice, repeat

from actgen.errors import SourceLocation
from actgen.loaders.yaml_events import Rows, YList
from actgen.loaders.yaml_keys import ID_PATTERN, PLAIN_NODE_KEYS, TEXT_NODE_KEYS, TEXT_TYPES
from actgen.model.elements import NODE_KINDS, Columns, Edge, EdgeKind, Node

_DURATION_TYPES = frozenset({float, type(None)})
_STR = frozenset({str})
_EDGE_KEYS = frozenset({"from", "to"})
_ID = ID_PATTERN.pattern.removeprefix("^").removesuffix(r"\Z")
_IDS = re.compile(rf"{_ID}(?:\n{_ID})*")  # ID_PATTERN over ids joined by newlines (see _valid_ids)
_NODE, _EDGE, _LOCATION = Node.build, Edge.build, SourceLocation.build
_CONTROL = EdgeKind.CONTROL
_GET = dict.get
_EMPTY = frozenset({"args", "outputs"})  # a plain node has neither


def all_plain(items: list) -> bool:
    """Whether every item is a plain dict (a one-line mapping of the bulk read), or the list is a
    big run's columns (``Rows``)."""
    return items.__class__ is Rows or (bool(items) and set(map(type, items)) == {dict})


def listed(items: YList) -> YList:
    """The list itself, or the dicts of a big run's columns (``Rows``) for the per-item path."""
    return items.as_list() if items.__class__ is Rows else items


def _columns(items: YList) -> tuple[set[str], Callable[[str], list | repeat], int, int]:
    """(the keys, each key's column, how many items, how many keys all hold) of plain dicts or Rows."""
    if items.__class__ is Rows:
        run = items.run
        return run.keys, lambda key: run.column(key) if key in run.keys else repeat(None), run.count, run.pairs
    keys = set().union(*items)
    return keys, lambda key: list(map(_GET, items, repeat(key))) if key in keys else repeat(None), len(items), -1


def _texts(column: list | repeat) -> bool:
    return column.__class__ is repeat or TEXT_TYPES.issuperset(map(type, column))


def _or_empty(column: list | repeat) -> list | repeat:
    """``value or ""`` over a column of texts and Nones."""
    if column.__class__ is repeat:
        return repeat("")
    return [value or "" for value in column] if None in column else column


def plain_nodes(items: YList, path: str) -> Columns | None:
    """The nodes of ``items`` (plain dicts or Rows, at ``items.item_lines``) as columns, when
    every one is a node of text values only that the per-item path would build as is; None
    otherwise. The records are made from the columns when first read (``model.elements.Columns``);
    the items are cleared (the tree is read once)."""
    keys, column, count, _pairs = _columns(items)
    if not PLAIN_NODE_KEYS.issuperset(keys) or "id" not in keys or "kind" not in keys:
        return None
    ids = column("id")
    kinds = list(map(NODE_KINDS.get, column("kind")))
    if None in kinds or not _STR.issuperset(map(type, ids)) or not _valid_ids(ids):
        return None
    name, lane, behavior, op, signal, decision_input, doc = map(column, TEXT_NODE_KEYS)
    if not all(map(_texts, (name, lane, behavior, op, signal, decision_input, doc))):
        return None
    duration = column("duration")
    if duration.__class__ is not repeat and not _DURATION_TYPES.issuperset(map(type, duration)):
        return None
    locations = map(_LOCATION, repeat(path), items.item_lines)
    items.clear()
    values = (
        ids, kinds, _or_empty(name), lane, behavior, op, iter(dict, None), duration, signal, repeat(()), decision_input,
        _or_empty(doc), locations,
    )  # fmt: skip
    return Columns(_NODE, Node.FIELDS, dict(zip(Node.FIELDS, values)), count, _EMPTY)


def _valid_ids(ids: list[str]) -> bool:
    """Whether every id matches ``ID_PATTERN``: one pattern over the ids joined by line breaks. A
    decoded value may hold a line break itself (``"s\\nx"`` in JSON): then the joined text has
    more of them than separators, and the per-item path names the id."""
    joined = "\n".join(ids)
    return joined.count("\n") == len(ids) - 1 and _IDS.fullmatch(joined) is not None


class PlainEdges:
    """Edges the column paths made (node to node, control, no pin, guard or name), kept as three
    columns until an activity's records are read (``columns``), or made at once (``records``)."""

    __slots__ = ("sources", "targets", "locations")

    def __init__(self) -> None:
        self.sources: list[str] = []
        self.targets: list[str] = []
        self.locations: list[SourceLocation] = []

    def add(self, sources: Iterable[str], targets: Iterable[str], locations: Iterable[SourceLocation]) -> None:
        self.sources.extend(sources)
        self.targets.extend(targets)
        self.locations.extend(locations)

    def records(self) -> list[Edge]:
        return _edges(self.sources, self.targets, self.locations)

    def columns(self) -> Columns:
        none = repeat(None)
        values = (self.sources, self.targets, none, none, none, repeat(1), repeat(_CONTROL), repeat(""), self.locations)
        return Columns(_EDGE, Edge.FIELDS, dict(zip(Edge.FIELDS, values)), len(self.sources))


def plain_edges(items: YList, path: str) -> PlainEdges | None:
    """The edges of ``items`` (plain dicts or Rows) when every one is ``{from: a, to: b}`` between
    two nodes (no pin, no ``$name``, nothing else); None otherwise. The items are cleared then."""
    keys, column, count, pairs = _columns(items)
    if keys != _EDGE_KEYS or (pairs if pairs >= 0 else sum(map(len, items))) != 2 * count:
        return None
    sources, targets = column("from"), column("to")
    if not _STR.issuperset(map(type, sources)) or not _STR.issuperset(map(type, targets)):
        return None
    ends = "\n".join(sources) + "\n" + "\n".join(targets)
    if "." in ends or "$" in ends or "" in sources or "" in targets:
        return None
    found = PlainEdges()
    found.add(sources, targets, map(_LOCATION, repeat(path), items.item_lines))
    items.clear()
    return found


def is_node_id(end: object) -> bool:
    """Whether an edge end names a node alone: text, not empty, no ``node.pin``, no ``$name``."""
    return end.__class__ is str and end != "" and "." not in end and "$" not in end  # type: ignore[operator]


def chain_edges(chain: list, loc_of: dict[int, SourceLocation], path: str, lines: list[int], into: PlainEdges) -> bool:
    """Add the edges of one ``flow`` chain of node ids (each to the next, at the line of its
    source) to ``into``; False when an entry is not text (the per-item path names it). ``loc_of``:
    locations by line."""
    if not _STR.issuperset(map(type, chain)):
        return False
    count = len(chain) - 1
    if count < 1:
        return True
    first = lines[0]
    if lines[count - 1] == first and len(set(lines[:count])) == 1:  # a one-line chain: one location
        loc = loc_of.get(first)
        if loc is None:
            loc = loc_of[first] = _LOCATION(path, first)
        locations: object = repeat(loc, count)
    else:
        locations = map(_LOCATION, repeat(path), lines[:count])
    into.add(islice(chain, count), islice(chain, 1, None), locations)
    return True


def _edges(sources, targets, locations) -> list[Edge]:
    none = repeat(None)
    return list(map(_EDGE, sources, targets, none, none, none, repeat(1), repeat(_CONTROL), repeat(""), locations))


def joined_edges(flow: list[Edge] | PlainEdges, edges: list[Edge] | PlainEdges) -> tuple[Edge, ...] | Columns:
    """The edges of ``flow`` then ``edges``: as columns when both are (the records made when read)."""
    if flow.__class__ is PlainEdges and (edges.__class__ is PlainEdges or not edges):
        if edges:
            flow.add(edges.sources, edges.targets, edges.locations)
        return flow.columns()
    if not flow and edges.__class__ is PlainEdges:
        return edges.columns()
    first = flow.records() if flow.__class__ is PlainEdges else flow
    second = edges.records() if edges.__class__ is PlainEdges else edges
    return (*first, *second)
