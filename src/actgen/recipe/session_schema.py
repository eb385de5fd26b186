"""The JSON Schema of a session file (``actgen-session/2``), for editors and other tools.

Drawn from the loader's own key lists (``actgen.recipe.session_file``), so the schema and the
loader cannot disagree on the shape: top-level keys, the geometry source, skill entries with
``retry`` and ``fallback``. Parameter specs are open objects here; what they may say depends on
the geometry source and is checked by ``actgen recipe make`` (docs/recipe.md, docs/cad.md).
"""

from __future__ import annotations

from typing import Any

from actgen.recipe.session_file import (
    ANNOTATED_FALLBACK_KEYS,
    ANNOTATED_SKILL_KEYS,
    FALLBACK_KEYS,
    FORMAT,
    MAX_RETRY,
    SKILL_KEYS,
)

_RETRY = {"type": "integer", "minimum": 1, "maximum": MAX_RETRY, "description": "the largest number of attempts"}
_TARGETS = {
    "anyOf": [{"type": "array", "items": {"type": "string"}}, {"type": "string", "description": "ids joined by ';'"}]
}
_FIELDS: dict[str, Any] = {
    "type": {"type": "string", "description": "the skill type (its rules apply)"},
    "part": {"type": "string"},
    "targets": _TARGETS,
    "order": {"type": "integer", "minimum": 1},
    "doc": {"type": "string"},
    "parameters": {"type": "object", "description": "per-entry overrides of the type's rules"},
    "retry": _RETRY,
}


def _entry(keys: tuple[str, ...], fallback: dict[str, Any] | None, required: list[str]) -> dict[str, Any]:
    properties = {key: _FIELDS[key] for key in keys if key != "fallback"}
    if fallback is not None:
        properties["fallback"] = fallback
    return {"type": "object", "properties": properties, "required": required, "additionalProperties": False}


def session_json_schema() -> dict[str, Any]:
    """The schema (draft 2020-12); an annotated-STEP session's skill entries are keyed by ``order``."""
    listed = _entry(SKILL_KEYS, _entry(FALLBACK_KEYS, None, []), ["type", "part"])
    annotated = _entry(ANNOTATED_SKILL_KEYS, _entry(ANNOTATED_FALLBACK_KEYS, None, []), ["order"])
    geometry = {
        "type": "object",
        "properties": {
            "parts": {"type": "object", "description": "inline geometry by name: {vertices, edges, faces} or {mesh}"},
            "step": {"type": "string", "description": "a STEP file, relative to the session (default of --step)"},
            "annotations": {"type": "boolean", "description": "skills and targets from the STEP file's annotations"},
        },
        "additionalProperties": False,
    }
    properties: dict[str, Any] = {
        "session": {"const": FORMAT},
        "task": {"type": "string", "description": "the task's name; with annotations: true its file"},
        "cell": {"type": "string", "description": "the cell file, relative to the session"},
        "library": {"type": "string"},
        "doc": {"type": "string"},
        "geometry": geometry,
        "instances": {"type": "object"},
        "targets": {"type": "object", "additionalProperties": {"type": "array", "items": {"type": "string"}}},
        "rules": {"type": "object", "additionalProperties": {"type": "object"}, "description": "per skill type"},
        "skills": {"type": "array"},
        "tolerances": {"type": "object"},
    }
    is_annotated = {
        "properties": {"geometry": {"properties": {"annotations": {"const": True}}, "required": ["annotations"]}}
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://actgen.invalid/schemas/actgen-session-2.json",
        "title": "actgen session file",
        "type": "object",
        "properties": properties,
        "required": ["session", "task", "cell"],
        "additionalProperties": False,
        "if": {**is_annotated, "required": ["geometry"]},
        "then": {"properties": {"skills": {"items": annotated}}},
        "else": {"required": ["instances", "skills"], "properties": {"skills": {"minItems": 1, "items": listed}}},
    }
