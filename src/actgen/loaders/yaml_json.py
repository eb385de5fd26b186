"""A model file written as indented JSON read by the C decoder, lines known from its layout.

JSON is YAML, so such a file always loaded, but the way libyaml reads any text: a dozen events and
a Python step per value (a 100,000-node model exported by a tool: 2.5 times the CPU and memory of
the same model written as block YAML, whose one-line items are read in bulk, ``yaml_lines``).
JSON as ``json.dump(indent=n)`` writes it puts one value on a line: an opening bracket (after its
key, if any), a scalar (after its key), an empty ``[]`` or ``{}``, or a closing bracket. When a
pattern confirms that every line is one of those, the line of every value is its place in the
order of the decoded values, so the tree ``yaml_events`` would make (each mapping, key and item at
its line) is known from ``json.loads``' result without reading the text again: the lists of flat
mappings (a big model's nodes and edges) stay the decoder's plain dicts, each at its line (as the
bulk read leaves its one-line items), their lines summed in C.

Only what both readers take the same way is admitted: printable characters (no tab, CR, NEL, LS,
PS or BOM), escapes but a surrogate's, numbers without an exponent (YAML 1.1 reads ``1e5`` as text), ``true``,
``false``, ``null``, keys of at most 1000 characters (libyaml's limit on a key is 1024), nesting
within ``yaml_events.MAX_DEPTH``. A key written twice leaves fewer values than lines and goes the
full way too, whose message names it. A plain dict has no line per key, so a model that has any
problem is read again the full way (``yaml_loader.load_yaml``): every message is the full way's.
tests/loadpath/test_yaml_json.py compares both ways.
"""

from __future__ import annotations

import json
import re
from itertools import accumulate, chain, count
from operator import add

from actgen.errors import ControlSignal
from actgen.loaders.yaml_events import MAX_DEPTH, YList, YMap

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any

# what YAML reads otherwise: a line break (NEL, LS, PS), a BOM, what it refuses as unprintable
_UNLIKE_CHARACTER = re.compile("[^\n\x20-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufefe\uff00-\ufffd\U00010000-\U0010ffff]")
_SURROGATE = re.compile(r"\\u[dD][89a-fA-F]")  # libyaml refuses a surrogate pair's escapes; json joins them
_MAX_KEY = 1000  # characters: libyaml takes a key of at most 1024 from its start to its ':'
_SCALARS = frozenset({str, int, float, bool, type(None)})


class _Unlike(ControlSignal):
    """What the event pass may take otherwise (nesting beyond its limit, a long key): the full way."""


def json_tree(text: str) -> Any:
    """The tree ``yaml_events.parse_tree(plain_items=True)`` makes of ``text`` when it is JSON laid
    out one value a line (see above), or None: the caller reads the text the usual way."""
    if not _one_value_a_line(text):
        return None
    try:
        data = json.loads(text, parse_float=_float, parse_constant=_refuse)
        root, after = _tree(data, 1, 0)
    except (ValueError, RecursionError, _Unlike):
        return None
    lines = text.count("\n") + (not text.endswith("\n"))
    return root if after == lines + 1 else None  # fewer values than lines: a key written twice


def _one_value_a_line(text: str) -> bool:
    """Whether every line of ``text`` holds at least one value (a bracket, a scalar, ``[]``, ``{}``):
    no blank line, none of commas alone, no key at a line's end; with as many values as lines
    (``json_tree``), every line holds exactly one. Also: only what both readers take alike."""
    if text[:1] not in "{[" or text.endswith(" ") or "\t" in text or "\r" in text or "\x7f" in text:
        return False
    if not text.isascii() and _UNLIKE_CHARACTER.search(text):
        return False
    if "\\" in text and _SURROGATE.search(text):
        return False
    if " \n" in text or "\n\n" in text or ":\n" in text:
        return False
    unspaced = text.replace(" ", "")  # (no line break inside a string: a line's start stays one)
    return "\n," not in unspaced and "\n:" not in unspaced  # a comma alone, or a key left on the line above


def _float(text: str) -> float:
    """A JSON number with a fraction; one with an exponent YAML 1.1 may read as text (``1e5``)."""
    if "e" in text or "E" in text:
        raise ValueError(text)
    return float(text)


def _refuse(text: str) -> None:
    """``NaN`` and ``Infinity``, which ``json.loads`` takes and YAML reads as text."""
    raise ValueError(text)


def _flat(items: list[dict]) -> bool:
    """Whether each of ``items`` is a mapping of scalars (two lines and one a key), not empty,
    keys not too long for libyaml: made in C, 0.1 us an item."""
    if 0 in map(len, items) or not _SCALARS.issuperset(map(type, chain.from_iterable(map(dict.values, items)))):
        return False
    return max(map(len, set().union(*items))) <= _MAX_KEY


def _tree(value: Any, line: int, depth: int) -> tuple[Any, int]:
    """``value`` (a dict or list) as YMap/YList at ``line``, and the line after its last one."""
    if depth >= MAX_DEPTH:
        raise _Unlike()
    if value.__class__ is dict:
        tree: Any = YMap(value)
        tree.line, keys = line, {}
        tree.key_lines = keys
        if not value:
            return tree, line + 1
        line += 1
        for key, item in value.items():
            if len(key) > _MAX_KEY:
                raise _Unlike()
            keys[key] = line
            if item.__class__ in _SCALARS:
                line += 1
            else:
                tree[key], line = _tree(item, line, depth + 1)
        return tree, line + 1
    tree = YList(value)
    tree.line = line
    if not value:
        tree.item_lines = []
        return tree, line + 1
    if _SCALARS.issuperset(map(type, value)):  # a list of ids (a flow chain): one a line
        tree.item_lines = list(range(line + 1, line + 1 + len(value)))
        return tree, line + 2 + len(value)
    if depth + 1 < MAX_DEPTH and set(map(type, value)) == {dict} and _flat(value):
        # flat mappings: a line for "{", one a key, one for "}"; the item k starts 2k lines
        # and the sizes of the k before it below the first
        starts = list(map(add, accumulate(map(len, value), initial=line + 1), count(0, 2)))
        tree.item_lines = starts[:-1]
        return tree, starts[-1] + 1
    tree.item_lines = lines = []
    line += 1
    for index, item in enumerate(value):
        lines.append(line)
        if item.__class__ in _SCALARS:
            line += 1
        else:
            tree[index], line = _tree(item, line, depth + 1)
    return tree, line + 1
