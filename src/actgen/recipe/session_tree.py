"""Task control in session files: ``retry: N`` and ``fallback: ENTRY`` on a skill entry.

A session's skills are a sequence; an entry may say ``retry: 3`` (at most three attempts) and
``fallback:`` another skill entry (its ``part`` and targets default to the entry's) to try when
the entry fails, itself with an optional ``retry``. A session that uses either writes a
version-2 recipe (``docs/tasks.md``) whose tree is that sequence; one that uses neither writes
the version-1 recipe it always did. Every geometry source goes through here (the authoring route
of ``actgen.recipe.session`` and the annotated-STEP route of ``actgen.cad.recipe``); the entries'
shape (keys, retry range, no nested fallback) was checked by ``actgen.recipe.session_file``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from actgen.loaders.yaml_tree import YMap

CONTROL_KEYS = ("retry", "fallback")
MakeSkill = Callable[[YMap, int, dict[str, Any]], dict[str, Any]]  # (fallback entry, order, its skill) -> skill


def _retry(entry: YMap, node: dict[str, Any]) -> dict[str, Any]:
    return {"retry": {"times": entry["retry"], "do": node}} if "retry" in entry else node


def control_tree(entries: list[tuple[YMap, dict[str, Any]]], make: MakeSkill) -> dict[str, Any] | None:
    """The recipe tree of the session's skills (None when no entry says retry or fallback).

    ``entries`` pairs each entry with its made skill, in sequence; ``make`` builds a fallback
    entry's skill with the next free order (after every listed skill)."""
    if not uses_control(entry for entry, _ in entries):
        return None
    next_order = max((skill["order"] for _, skill in entries), default=0) + 1
    items = []
    for entry, skill in entries:
        node = _retry(entry, {"skill": skill["order"]})
        if "fallback" in entry:
            other = make(entry["fallback"], next_order, skill)
            next_order += 1
            node = {"fallback": [node, _retry(entry["fallback"], {"skill": other["order"]})]}
        items.append(node)
    return {"sequence": items}


def uses_control(entries: Iterable[Any]) -> bool:
    return any(isinstance(e, dict) and any(k in e for k in CONTROL_KEYS) for e in entries)
