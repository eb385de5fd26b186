"""The one-line items of a big model read in bulk, before libyaml sees the text.

Big models are long runs of one-line flow items (``- {id: a1, kind: action, op: w}``, ``- [a, b]``);
libyaml spends ten events and a Python call on each. Here every run of such lines (one after
another at the same indentation) is found by one regular expression, and all bodies are rewritten
as JSON text and decoded by the C decoder at once. That is exact because the bodies admit only
names and plain scalars: no quotes, brackets, comments, anchors or tags, spaces, commas and colons
only as the separators ``", "`` and ``": "`` (counted), no empty key or value; keys are names and
values that may be numbers, booleans, nulls or dates are typed as YAML 1.1 types them.

The run's first line becomes a placeholder item and its other lines blank, so every line number
libyaml reports stays what it was; the event pass (``yaml_events``) puts the run's items in place
of the placeholder. Anything the bulk read cannot vouch for returns None and the file goes the
full way; so does a file where a placeholder is not met exactly once as an item of a block list
(the lines sat in a block scalar). tests/loadpath/test_yaml_events.py compares both ways.
"""

from __future__ import annotations

import json
import re
from typing import Any, Protocol

from actgen.loaders.yaml_rows import MIN_ROWS, Columned, admitted, decode_rows, plain_keys

MARK = "\ue000"  # a private-use character: a file that holds one is read the full way
_BODY = r"[A-Za-z0-9_.$+\-,: ]+"
# a run: lines that are all one-line mappings (or all one-line lists) at the same indentation
RUN = re.compile(
    rf"^( *)- \{{{_BODY}\}} *(?:\n\1- \{{{_BODY}\}} *)*$|^( *)- \[{_BODY}\] *(?:\n\2- \[{_BODY}\] *)*$", re.M
)
_MAP_BODY = re.compile(r"- \{([^}]*)\}")
_LIST_BODY = re.compile(r"- \[([^\]]*)\]")
# in the joined bodies: values that may read as something other than text, and values whose
# first character needs a second look ("-x" is text, "-" or "--" are not what the pattern admits)
# (map bodies joined: a value follows ": "; list values joined by '","': one starts the text)
_MAP_TYPED = re.compile(r': ([-0-9+.nNtTfFyYoO][^,"]*)')
_LIST_TYPED = re.compile(r'(?:^|",")([-0-9+.nNtTfFyYoO][^,"]*)')
# YAML line breaks other than "\n" (CRLF is made "\n" first): line counts would differ from libyaml's
_OTHER_BREAKS = re.compile("[\r\x85\u2028\u2029]")

Run = tuple["list[Any] | Columned", list[int]]  # the items of one run (or its columns) and the line of each


class Typing(Protocol):
    """How the event pass types plain scalars (``yaml_events``), so both ways agree."""

    def is_name(self, key: str) -> bool: ...

    def values(self, values: set[str]) -> dict[str, Any]: ...


class Runs:
    """What the bulk read found: each run's bodies and lines, decoded on ``decode``."""

    def __init__(self) -> None:
        self.maps: list[str] = []  # bodies of mapping items, in text order
        self.lists: list[str] = []
        self.shape: list[tuple[bool, int, int, int]] = []  # (is a map, first body, how many, first line)

    def decode(self, ymap: type, ylist: type, typed: Typing) -> list[Run] | None:
        """The runs as (items, lines), or None when something needs the full way. For plain dicts
        (the model loader's), a big run's items may come as columns (``yaml_rows.Columned``)."""
        try:
            columned = self._columned(typed) if ymap is dict else {}
            rest = [body for number, (is_map, first, count, _line) in enumerate(self.shape)
                    if is_map and number not in columned for body in self.maps[first : first + count]]  # fmt: skip
            maps = _maps(rest, ymap, typed)
            lists = self._lists(ylist, typed)
        except ValueError:  # not the JSON the rewrite makes: the text was not simple after all
            return None
        if maps is None or lists is None:
            return None
        runs: list[Run] = []
        taken = 0
        for number, (is_map, first, count, line) in enumerate(self.shape):
            lines = list(range(line, line + count))
            if number in columned:
                runs.append((columned[number], lines))
                continue
            if is_map:
                items, taken = maps[taken : taken + count], taken + count
            else:
                items = lists[first : first + count]
            if not is_map or ymap is not dict:  # plain dicts: the line is the list's item line alone
                for item, at in zip(items, lines):
                    item.line = at
            if not is_map:
                for item in items:
                    item.item_lines = [item.line] * len(item)
            runs.append((items, lines))
        return runs

    def _columned(self, typed: Typing) -> dict[int, Columned]:
        """The big runs of mappings that decode as columns, by run number."""
        found = {}
        for number, (is_map, first, count, _line) in enumerate(self.shape):
            if is_map and count >= MIN_ROWS:
                run = decode_rows(self.maps[first : first + count], typed, lambda bodies: _maps(bodies, dict, typed))
                if run is not None:
                    found[number] = run
        return found

    def _lists(self, ylist: type, typed: Typing) -> list[Any] | None:
        if not self.lists:
            return []
        joined = '"],["'.join(self.lists)
        commas = joined.count(", ")
        if ":" in joined or joined.count(" ") != commas or joined.count(",") != commas + len(self.lists) - 1:
            return None
        text = '[["' + joined.replace(", ", '","') + '"]]'
        if '""' in text:
            return None
        items = json.loads(text)
        candidates = set(_LIST_TYPED.findall('","'.join(self.lists).replace(", ", '","')))
        if not admitted(candidates):
            return None
        retyped = typed.values(candidates)
        if retyped:
            return [ylist([retyped.get(v, v) for v in item]) for item in items]
        return [ylist(item) for item in items]


def _maps(bodies: list[str], ymap: type, typed: Typing) -> list[Any] | None:
    """The mappings of ``bodies``, one each (``ymap`` or plain dicts), or None."""
    if not bodies:
        return []
    joined = '"},{"'.join(bodies)
    pairs, commas = joined.count(": "), joined.count(", ")
    if joined.count(" ") != pairs + commas or joined.count(":") != pairs:
        return None
    if joined.count(",") != commas + len(bodies) - 1:
        return None
    text = '[{"' + joined.replace(", ", '","').replace(": ", '":"') + '"}]'
    if '""' in text:
        return None  # an empty key or value
    candidates = set(_MAP_TYPED.findall(joined))  # the values that start with a sign among them
    if not admitted(candidates):
        return None
    text, retyped = _as_json_values(text, typed.values(candidates))
    items = json.loads(text, object_pairs_hook=ymap) if ymap is not dict else json.loads(text)
    if sum(map(len, items)) != pairs:
        return None  # a key twice in one item: the full way names it
    if not plain_keys(set().union(*items), typed):
        return None
    if retyped:  # what JSON cannot write (a date): put in place item by item
        unchanged = retyped.keys().isdisjoint
        for item in items:
            if not unchanged(item.values()):
                for key, value in item.items():
                    if value in retyped:
                        item[key] = retyped[value]
    return items


def _as_json_values(text: str, retyped: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """``text`` (the JSON of map bodies) with each retyped value that JSON can write (a number, a
    boolean, null) written as such, so the decoder makes it; and the values it cannot write. A
    value is the whole text between ``":"`` and the next quote: a key never follows ``":"``, and
    no value holds a quote."""
    left = {}
    for value, typed in retyped.items():
        literal = _json_literal(typed)
        if literal is None:
            left[value] = typed
            continue
        text = text.replace(f'":"{value}"', f'":{literal}')
    return text, left


_JSON_WORDS = {None: "null", True: "true", False: "false"}
_JSON_SPECIAL = {"inf": "Infinity", "-inf": "-Infinity", "nan": "NaN"}  # as the decoder reads them


def _json_literal(value: Any) -> str | None:
    """The JSON text ``json.loads`` reads back as ``value`` exactly, or None: what ``json.dumps``
    writes (a repr; ``Infinity`` and ``NaN``), without an encoder made per value of every file."""
    if value is None or value.__class__ is bool:
        return _JSON_WORDS[value]
    if value.__class__ is int:
        return int.__repr__(value)
    if value.__class__ is float:
        text = float.__repr__(value)
        return _JSON_SPECIAL.get(text, text)
    return None


def _bodies(text: str, start: int, end: int, indent: str, is_map: bool) -> list[str]:
    """The bodies of the run at ``text[start:end]``: split between one item's closing bracket and
    the next one's opening (faster than a pattern) unless a line ends in spaces."""
    if text[end - 1] == " " or text.find(" \n", start, end) >= 0:
        return (_MAP_BODY if is_map else _LIST_BODY).findall(text, start, end)
    between = ("}\n" if is_map else "]\n") + indent + ("- {" if is_map else "- [")
    return text[start + len(indent) + 3 : end - 1].split(between)


def find_runs(text: str) -> tuple[str, Runs] | None:
    """``text`` with each run of one-line items made one placeholder line (and blank lines), and
    the runs; None when the text holds no such line or cannot be read this way."""
    if MARK in text or ("- {" not in text and "- [" not in text):
        return None
    if "\r" in text:
        text = text.replace("\r\n", "\n")  # YAML reads CRLF as one line break, as "\n"
        if "\r" in text:
            return None
    if not text.isascii() and _OTHER_BREAKS.search(text):  # (isascii is a flag: no scan of ASCII text)
        return None
    runs = Runs()
    pieces: list[str] = []
    count = text.count
    position, line = 0, 1
    for match in RUN.finditer(text):
        start, end = match.span()
        line += count("\n", position, start)
        is_map = match.group(1) is not None
        found = _bodies(text, start, end, match.group(1 if is_map else 2), is_map)
        bodies = runs.maps if is_map else runs.lists
        runs.shape.append((is_map, len(bodies), len(found), line))
        bodies.extend(found)
        pieces.append(text[position:start])
        pieces.append(f"{match.group(1 if is_map else 2)}- {MARK}{len(runs.shape) - 1}" + "\n" * (len(found) - 1))
        line += len(found) - 1
        position = end
    if not runs.shape:
        return None
    pieces.append(text[position:])
    return "".join(pieces), runs
