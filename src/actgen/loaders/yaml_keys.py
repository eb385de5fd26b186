"""The words of the YAML model shape: its keys, the patterns of ids and names, and how a value
is described in a message. Shared by the loader (``yaml_loader``) and what reads the same shape."""

from __future__ import annotations

import math
import re
from typing import Any

ACTIVITY_KEYS = ("activity", "layer", "doc", "parameters", "outputs", "lanes", "nodes", "flow", "edges")
NODE_KEYS = (
    "id",
    "kind",
    "lane",
    "behavior",
    "args",
    "op",
    "duration",
    "signal",
    "name",
    "doc",
    "outputs",
    "decision_input",
)
EDGE_KEYS = ("from", "to", "guard", "weight", "name")
PARAMETER_KEYS = ("name", "type", "default", "unit", "range", "doc")
PIN_KEYS = ("name", "type", "range")
LANE_KEYS = ("name", "concurrent", "doc")

ID_PATTERN = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_\-]*\Z")
NAME_PATTERN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*\Z")
# A node of text values only (most of a big model), built without the per-field checks: the
# loader's per-item fast path and yaml_columns' per-column one read these same rules.
PLAIN_NODE_KEYS = frozenset(NODE_KEYS) - {"args", "outputs"}
TEXT_NODE_KEYS = ("name", "lane", "behavior", "op", "signal", "decision_input", "doc")
TEXT_TYPES = frozenset({str, type(None)})


def endpoint(text: str) -> tuple[str, str | None]:
    """``node.pin`` splits into node and pin; ``$name`` and plain ids stay whole."""
    if text.startswith("$") or "." not in text:
        return text, None
    node, pin = text.split(".", 1)
    return node, pin


def guard_text(guard: Any) -> str | None:
    if guard is None:
        return None
    if isinstance(guard, bool):
        return "true" if guard else "false"
    return str(guard)


def describe_kind(value: Any) -> str:
    if value is None:
        return "nothing"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return f"{type(value).__name__} {value!r}"[:80]


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
