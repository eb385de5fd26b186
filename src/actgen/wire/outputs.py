"""Output references: a recipe parameter ``{"output_of": {"order": N, "output": NAME}, "local": ...}``
filled from an earlier skill's outputs. One resolution for both runners of a recipe, the task
interpreter (``actgen.runtime``) and the generated Python task controller (``actgen.wire.support``):
each maps ``OutputReferenceError`` to its own report (a failed skill, a failed controller step).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from actgen.errors import ActgenError
from actgen.geometry.frames import path_in_frame, pose_in_frame

Produced = Mapping[int, Mapping[str, Any]]  # a skill's order -> the outputs it produced


class OutputReferenceError(ActgenError):
    """An output reference cannot be filled: the skill it names produced no such output (it failed,
    did not run, or found nothing), or the output is not a frame the ``local`` pose can be put in."""


def resolve_reference(value: Any, produced: Produced, name: str) -> Any:
    """``value`` itself, or, for an output reference, the earlier skill's output: as it is, or with
    ``local`` (a pose or a path given in that output's frame) expressed in the frame's parent."""
    if not (isinstance(value, dict) and "output_of" in value):
        return value
    source = value["output_of"]
    result = produced.get(source["order"], {}).get(source["output"])
    if result is None:
        raise OutputReferenceError(f"parameter {name!r}: skill {source['order']} produced no {source['output']!r}")
    local = value.get("local")
    if local is None:
        return result
    try:
        if isinstance(local, list):
            return [p.to_json() for p in path_in_frame(result, local)]
        return pose_in_frame(result, local).to_json()
    except (ActgenError, ValueError, TypeError) as exc:  # a malformed frame fails the skill, never the runner
        raise OutputReferenceError(
            f"parameter {name!r}: output {source['output']!r} of skill {source['order']} is not a frame: {exc}"
        ) from None


def resolve_parameters(parameters: Mapping[str, Any], produced: Produced) -> dict[str, Any]:
    """Every parameter of one skill, output references filled (``resolve_reference``)."""
    return {name: resolve_reference(value, produced, name) for name, value in parameters.items()}
