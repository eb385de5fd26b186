"""A big run of one-line mappings decoded column by column, without a dict per item.

A big model's nodes are a run of ``- {id: a1, kind: action, op: w, lane: l}`` lines, nearly all
with the same keys in the same order (the initial and final nodes differ). Decoded into a dict
each (``yaml_lines``), 100,000 of them took the C decoder 0.2 s and 45 MiB only for the loader to
take each key's values out as a column again (``yaml_columns``). Here the items that have the keys
of the run's middle item, in that order, are confirmed by one pattern each (in C), their keys are
cut out of the text (``", op: "`` becomes ``'","'``: a value holds no comma, colon or space) and
the values decoded as one flat list of strings, each key's column a slice of it; the few others
are decoded as dicts and put in place. ``Columned`` keeps the columns; the model loader reads an
activity's nodes and edges from them (``yaml_columns``) or asks for the dicts (``dicts``), made
only then, equal to what the dict way gives. Used for an activity's ``nodes`` and ``edges`` alone
(``yaml_events.Rows``); tests/loadpath/test_loader_both_ways.py compares both ways.
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from itertools import compress, repeat

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any

_VALUE = re.compile(r"(?:[A-Za-z0-9_$]|[-+.][A-Za-z0-9_])[A-Za-z0-9_.$+\-]*")  # a value the bulk read admits
MIN_ROWS = 256  # smaller runs: the dict way (the columns' patterns cost more than they save)
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")  # a key the bulk read admits (and then the event pass's typing)
_TYPED = re.compile(r": ([-0-9+.nNtTfFyYoO][^,\n]*)")  # yaml_lines' _MAP_TYPED over bodies joined by "\n"


class Columned:
    """A run's items as columns: the common items' values by key, the others as dicts by index."""

    __slots__ = ("keys", "order", "common", "others", "count", "pairs")

    def __init__(self, order: list[str], common: dict[str, list], others: dict[int, dict], total: int):
        self.order, self.common, self.others, self.count = order, common, others, total
        self.keys = set(order).union(*others.values())  # every key some item has
        self.pairs = len(order) * (total - len(others)) + sum(map(len, others.values()))

    def column(self, key: str) -> list[Any]:
        """Each item's value of ``key`` in item order (None where an item has none)."""
        values = self.common.get(key)
        if values is None:
            values = [None] * (self.count - len(self.others))
        if not self.others:
            return values
        return _merged(values, {index: item.get(key) for index, item in self.others.items()})

    def dicts(self) -> list[dict]:
        """The items as the dict way decodes them (keys in their text's order)."""
        columns = [self.common[key] for key in self.order]
        return _merged(list(map(dict, map(zip, repeat(self.order), zip(*columns)))), self.others)


def _merged(values: list[Any], others: dict[int, Any]) -> list[Any]:
    """``values`` with each of ``others`` at its index (ascending): one pass, a slice per other."""
    merged: list[Any] = []
    taken = 0
    for index, value in others.items():
        upto = taken + index - len(merged)
        merged.extend(values[taken:upto])
        merged.append(value)
        taken = upto
    merged.extend(values[taken:])
    return merged


def _shared(column: list[str]) -> list[str]:
    """``column`` with one string object per distinct value when values repeat (a lane, an op:
    100,000 copies of ``"l"`` are 5 MiB that the run keeps), made in C."""
    if len(set(column[:64])) * 4 > min(len(column), 64):
        return column
    one = dict(zip(column, column))
    return list(map(one.__getitem__, column))


def _odd(joined: str, order: list[str], most: int) -> list[int] | None:
    """The indexes of the items of ``joined`` (bodies between line breaks) that are not
    ``order``'s keys with plain values, or None when there are more than ``most``. One pattern
    runs over each stretch of such items in C, stopping at the next other item."""
    stretch = _stretch(tuple(order))
    found: list[int] = []
    position, index, end = 0, 0, len(joined)
    while True:
        stop = stretch.match(joined, position).end()
        if stop == end:
            return found
        index += joined.count("\n", position, stop)
        found.append(index)
        if len(found) > most:
            return None
        position, index = joined.find("\n", stop) + 1, index + 1
        if not position:  # the last item was the other one
            return found


@lru_cache(maxsize=64)
def _stretch(order: tuple[str, ...]) -> re.Pattern:
    row = ", ".join(f"{key}: [A-Za-z0-9_.$+\\-]+" for key in order)
    return re.compile(f"(?:{row}\n)*(?:{row}\\Z)?")


def admitted(values: set[str]) -> bool:
    """Whether every value that starts with a sign or a dot is one the line pattern admits."""
    return all(_VALUE.fullmatch(value) for value in values if value[0] in "-+.")


def plain_keys(keys: Any, typed: Any) -> bool:
    """Whether every key of ``keys`` is one the bulk read may take: a plain name (``_KEY``) that
    the event pass also types as a name (``typed.is_name``)."""
    return all(_KEY.fullmatch(key) and typed.is_name(key) for key in keys)


def decode_rows(bodies: list[str], typed: Any, dicts: Callable[[list[str]], list | None]) -> Columned | None:
    """The run of ``bodies`` (mapping bodies, ``yaml_lines``' counts of separators already
    confirmed) as columns, or None: the caller decodes it the dict way. ``typed``: the event pass's
    typing (``yaml_lines.Typing``); ``dicts``: the dict way, for the items of other keys."""
    middle = bodies[len(bodies) // 2]
    order = [pair.partition(": ")[0] for pair in middle.split(", ")]
    if len(set(order)) != len(order) or not plain_keys(order, typed):
        return None
    joined = "\n".join(bodies)
    indexes = _odd(joined, order, len(bodies) // 8)
    if indexes is None:
        return None
    others: dict[int, dict] = {}
    if indexes:
        decoded = dicts([bodies[index] for index in indexes])
        if decoded is None:
            return None
        others = dict(zip(indexes, decoded))
        same = bytearray(b"\x01") * len(bodies)
        for index in indexes:
            same[index] = 0
        bodies = list(compress(bodies, same))
        joined = "\n".join(bodies)
    candidates = set(_TYPED.findall(joined))
    if not admitted(candidates):
        return None
    text = joined.removeprefix(f"{order[0]}: ").replace(f"\n{order[0]}: ", '","')
    for key in order[1:]:
        text = text.replace(f", {key}: ", '","')
    values = json.loads('["' + text + '"]')
    if len(values) != len(order) * len(bodies):
        return None
    common = {key: _shared(values[place :: len(order)]) for place, key in enumerate(order)}
    retyped = typed.values(candidates)
    if retyped:  # numbers, booleans, nulls, dates: as the event pass types them
        found = retyped.keys().isdisjoint
        for key, column in common.items():
            if not found(column):
                common[key] = list(map(retyped.get, column, column))
    return Columned(order, common, others, len(bodies) + len(others))
