"""The few lines a big model file keeps once its runs are read in bulk, read without libyaml.

After ``yaml_lines`` has taken the runs of one-line items, a generated model file is a dozen
top-level lines: ``key: value``, ``key: [a, b]`` and ``key:`` over a run's placeholder. Making a
libyaml parser and walking its events for them cost more than the runs themselves in a library of
a thousand small files. Here each of those lines is matched by a strict pattern and typed as the
event pass types it (``yaml_events``' YAML 1.1 resolvers); the mapping, each key and each list
take the line libyaml would give them. A text with any other line (a comment, a quote, a nested
mapping, a tab, a repeated key) returns None and goes the event way.
tests/loadpath/test_yaml_simple.py compares both ways.
"""

from __future__ import annotations

import re
from itertools import compress, count

from actgen.loaders.yaml_lines import MARK

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any

_KEY = r"[A-Za-z_][A-Za-z0-9_]*"
_WORD = r"(?:[A-Za-z0-9_$]|[-+.][A-Za-z0-9_])[A-Za-z0-9_.$+\-]*"  # yaml_lines' _VALUE
# a plain scalar of words with single spaces between them: no indicator, comma, colon or '#'
_SCALAR = rf"{_WORD}(?: [A-Za-z0-9_.$+\-]+)*"
LINE = re.compile(
    rf"(?P<key>{_KEY}):(?: (?P<scalar>{_SCALAR})| \[(?P<items>{_WORD}(?:, {_WORD})*)?\])?"
    rf"|(?P<indent> *)- {MARK}(?P<run>[0-9]+)"
)


def simple_root(
    text: str, runs: list, ymap: type, ylist: type, typed: Callable[[str], Any], placed: Callable[..., Any]
) -> Any:
    """The top-level mapping of ``text`` (the runs of ``runs`` in place of their placeholders,
    each run taken once), or None when a line is not one of the simple forms. ``typed``: the
    value a plain scalar reads as; ``placed(items, lines, line, key)``: a run as a key's list."""
    root = ymap()
    root.key_lines = {}
    pending: str | None = None  # a key written "key:" waiting for its run (or for nothing: null)
    taken: set[int] = set()
    lines = text.split("\n")  # most are the blank lines a run leaves: skipped in C, numbers kept
    for number, line in zip(compress(count(1), lines), filter(None, lines)):
        found = LINE.fullmatch(line)
        if found is None:
            return None
        run = found.group("run")
        if run is not None:
            index = int(run)
            if pending is None or index in taken or index >= len(runs) or runs[index] is None:
                return None
            items, lines = runs[index]
            root[pending] = placed(items, lines, number, pending)
            taken.add(index)
            pending = None
            continue
        key = found.group("key")
        if key in root or key == pending or not _is_name(key, typed):
            return None
        if pending is not None:
            root[pending] = None  # "key:" with nothing below it
        if not root.key_lines:
            root.line = number
        root.key_lines[key] = number
        pending = None
        scalar, items = found.group("scalar"), found.group("items")
        if scalar is not None:
            root[key] = typed(scalar)
        elif found.group(0).endswith("]"):
            value = ylist(map(typed, items.split(", ")) if items else ())
            value.line, value.item_lines = number, [number] * len(value)
            root[key] = value
        else:
            pending = key
    if pending is not None:
        root[pending] = None
    if not root.key_lines or len(taken) != len(runs):
        return None
    return root


def _is_name(key: str, typed: Callable[[str], Any]) -> bool:
    """A key the event pass keeps as its text: one that reads as text (``on``, ``yes`` read as
    booleans there, whose text is kept too, but are left to it here)."""
    return typed(key).__class__ is str
