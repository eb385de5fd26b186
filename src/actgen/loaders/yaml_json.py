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
PS or BOM), escapes but a surrogate's, numbers without an exponent (YAML 1.1 reads ``1e5`` as
text), ``true``, ``false``, ``null``, keys of at most 1000 characters (libyaml's limit on a key is
1024 written characters up to its ``:``, spaces before it too: with an escape in the text, 166
decoded ones, ``\\u00e9`` being six),
nesting within ``yaml_events.MAX_DEPTH``. A key written twice goes the full way too, whose message
names it: the keys decoded are counted against the keys written (each ``":`` of the text when no
quote is escaped; otherwise the decoder refuses a mapping with fewer keys than pairs), since a
value lost to a duplicate would let a line with two values (``"a": 1, "a": 2,``) pass the count of
lines. A plain dict has no line per key, so a model that has any problem is read again the full
way (``yaml_loader.load_yaml``): every message is the full way's.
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
_GAP = re.compile(r'" +:')  # what libyaml counts too: the spaces between a key and its ':'
_SCALARS = frozenset({str, int, float, bool, type(None)})


class _Unlike(ControlSignal):
    """What the event pass may take otherwise (nesting beyond its limit, a long key): the full way."""


def json_tree(text: str) -> Any:
    """The tree ``yaml_events.parse_tree(plain_items=True)`` makes of ``text`` when it is JSON laid
    out one value a line (see above), or None: the caller reads the text the usual way."""
    written = _keys_written(text)
    if written is None:
        return None
    quoted = written < 0  # a quote escaped: keys are not counted in the text but while decoding
    gap = 0  # the most spaces between a key and its ':' (each '":' of the text less than unspaced: some)
    if not quoted and text.count('":') != written or quoted and '" ' in text:
        gap = max(map(len, _GAP.findall(text)), default=2) - 2
    walk = _Walk((_MAX_KEY - gap) // (6 if "\\" in text else 1))  # "\u00e9": 6 written for 1 decoded
    try:
        data = json.loads(
            text, parse_float=_float, parse_constant=_refuse, object_pairs_hook=_unique if quoted else None
        )
        root, after = walk.tree(data, 1, 0)
    except (ValueError, RecursionError, _Unlike):
        return None
    if not quoted and walk.keys != written:
        return None  # a key written twice: its value lost, so a line may hold two values (see above)
    lines = text.count("\n") + (not text.endswith("\n"))
    return root if after == lines + 1 else None  # more values than lines: two on a line


def _keys_written(text: str) -> int | None:
    """How many keys ``text`` writes (-1: not counted, a quote is escaped), or None when a line of
    ``text`` holds no value (a bracket, a scalar, ``[]``, ``{}``): a blank line, a comma alone, a
    key at a line's end. With as many values decoded as lines and as many keys decoded as written
    (no value lost to a key written twice), every line holds exactly one. Also None for what both
    readers may not take alike."""
    if text[:1] not in "{[" or text.endswith(" ") or "\t" in text or "\r" in text or "\x7f" in text:
        return None
    if not text.isascii() and _UNLIKE_CHARACTER.search(text):
        return None
    if "\\" in text and _SURROGATE.search(text):
        return None
    if " \n" in text or "\n\n" in text or ":\n" in text:
        return None
    unspaced = text.replace(" ", "")  # (no line break inside a string: a line's start stays one)
    if "\n," in unspaced or "\n:" in unspaced:  # a comma alone, or a key left on the line above
        return None
    if "[\n]" in unspaced or "{\n}" in unspaced:  # an empty container over two lines: its second holds no value
        return None
    # with no quote escaped every '"' opens or closes a string: each '":' ends a key, each key ends so
    return -1 if "\\" in text and '\\"' in text else unspaced.count('":')


def _unique(pairs: list[tuple[str, Any]]) -> dict:
    """A mapping's pairs as a dict, refused when a key is written twice (the full way names it)."""
    mapping = dict(pairs)
    if len(mapping) != len(pairs):
        raise ValueError("a key twice")
    return mapping


def _float(text: str) -> float:
    """A JSON number with a fraction; one with an exponent YAML 1.1 may read as text (``1e5``)."""
    if "e" in text or "E" in text:
        raise ValueError(text)
    return float(text)


def _refuse(text: str) -> None:
    """``NaN`` and ``Infinity``, which ``json.loads`` takes and YAML reads as text."""
    raise ValueError(text)


class _Walk:
    """One pass over the decoded value making the tree; counts the keys decoded (against those
    written) and refuses a key longer than ``longest`` decoded characters (libyaml counts written
    ones: with an escape in the text, a sixth of its limit)."""

    __slots__ = ("keys", "longest")

    def __init__(self, longest: int) -> None:
        self.keys, self.longest = 0, longest

    def tree(self, value: Any, line: int, depth: int) -> tuple[Any, int]:
        """``value`` (a dict or list) as YMap/YList at ``line``, and the line after its last one."""
        if depth >= MAX_DEPTH:
            raise _Unlike()
        if value.__class__ is dict:
            return self._mapping(value, line, depth)
        tree = YList(value)
        tree.line = line
        if not value:
            tree.item_lines = []
            return tree, line + 1
        if _SCALARS.issuperset(map(type, value)):  # a list of ids (a flow chain): one a line
            tree.item_lines = list(range(line + 1, line + 1 + len(value)))
            return tree, line + 2 + len(value)
        if depth + 1 < MAX_DEPTH and set(map(type, value)) == {dict} and self._flat(value):
            # flat mappings: a line for "{", one a key, one for "}"; the item k starts 2k lines
            # and the sizes of the k before it below the first
            starts = list(map(add, accumulate(map(len, value), initial=line + 1), count(0, 2)))
            tree.item_lines = starts[:-1]
            self.keys += starts[-1] - line - 1 - 2 * len(value)
            return tree, starts[-1] + 1
        tree.item_lines = lines = []
        line += 1
        for index, item in enumerate(value):
            lines.append(line)
            if item.__class__ in _SCALARS:
                line += 1
            else:
                tree[index], line = self.tree(item, line, depth + 1)
        return tree, line + 1

    def _mapping(self, value: dict, line: int, depth: int) -> tuple[Any, int]:
        tree: Any = YMap(value)
        tree.line, keys = line, {}
        tree.key_lines = keys
        self.keys += len(value)
        if not value:
            return tree, line + 1
        line += 1
        for key, item in value.items():
            if len(key) > self.longest:
                raise _Unlike()
            keys[key] = line
            if item.__class__ in _SCALARS:
                line += 1
            else:
                tree[key], line = self.tree(item, line, depth + 1)
        return tree, line + 1

    def _flat(self, items: list[dict]) -> bool:
        """Whether each of ``items`` is a mapping of scalars (two lines and one a key), not empty,
        keys not too long for libyaml: made in C, 0.1 us an item."""
        if 0 in map(len, items) or not _SCALARS.issuperset(map(type, chain.from_iterable(map(dict.values, items)))):
            return False
        return max(map(len, set().union(*items))) <= self.longest
