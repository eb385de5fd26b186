"""The one parameter-derivation engine behind every session (``actgen recipe make``).

A session file (one schema, ``actgen-session/2``, read by ``actgen.recipe.session_file``) names
each skill parameter once, as its type's rule or an entry's override: a literal, a pose from
selected geometry, a pose ``relative_to`` another parameter, or a feature set. What every
geometry source shares is decided here, once:

- ``offset_pose``: an offset ``{translate, rotate_deg}`` as a pose, applied in the pose's own frame;
- ``Resolver``: parameters resolved in order and on demand (for ``relative_to``), cycles refused;
- ``localisation_frame_problem``: a localised part's frame must be its localisation frame;
- ``recipe_skill`` / ``recipe_document``: the control recipe the derived skills make (format,
  units, rounding); ``actgen.recipe.session_tree`` adds retry and fallback.

The geometry sources plug in and differ only in how a selection is read: listed skills on inline,
OBJ or STEP instances (``actgen.recipe.session``, selections by ``actgen.recipe.session_specs``,
geometry from ``actgen.recipe.session_parts.GEOMETRY_READERS``: inline and OBJ here, STEP
registered by ``actgen.cad``), and an annotated STEP file whose annotations give the sequence
(``actgen.cad.recipe``, selections of OpenCascade faces, wires and edges by ``actgen.cad.rules``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from actgen.geometry.pose import Pose
from actgen.recipe.model import FORMAT
from actgen.recipe.source import round_floats

DECIMALS = 10  # 0.1 nm, 1e-10 in a quaternion: readable files that stay exact enough
UNITS = {"length": "m", "orientation": "quaternion_wxyz", "time": "s"}


def offset_pose(translate: Sequence[float] | None = None, rotate_deg: Sequence[float] | None = None) -> Pose:
    """An offset in the pose's own frame: rotate by ``rotate_deg`` (x, y, z Euler, degrees), then translate."""
    return Pose.from_euler_deg(list(rotate_deg or (0.0, 0.0, 0.0)), list(translate or (0.0, 0.0, 0.0)))


class Resolver:
    """Named parameter specs resolved once each, on demand, with cycles refused.

    ``build(name)`` derives one parameter (and may call ``resolve`` for another); ``problem(message)``
    makes the route's own error (with its line or its place in the session)."""

    def __init__(self, names: Iterable[str], build: Callable[[str], Any], problem: Callable[[str], Exception]):
        self.names = list(names)
        self.build = build
        self.problem = problem
        self.resolved: dict[str, Any] = {}
        self.resolving: list[str] = []

    def resolve(
        self,
        name: str,
        problem: Callable[[str], Exception] | None = None,
        missing: str = "no parameter {name!r} to be relative to",
        what: str = "parameters",
    ) -> Any:
        """The value of ``name``, built once; ``problem`` (default: the resolver's) words a refusal."""
        problem = problem or self.problem
        if name in self.resolved:
            return self.resolved[name]
        if name not in self.names:
            raise problem(missing.format(name=name, known=", ".join(self.names)))
        if name in self.resolving:
            raise problem(f"{what} refer to each other in a cycle: {' -> '.join([*self.resolving, name])}")
        self.resolving.append(name)
        try:
            self.resolved[name] = self.build(name)
        finally:
            self.resolving.pop()
        return self.resolved[name]


def localisation_frame_problem(local_vertices: np.ndarray, part_id: str, fix_axis: str, fix_origin: str) -> str | None:
    """Why a localised part's frame is not its localisation frame (docs/cell.md: origin at the centre
    of its bounding box, x along its longest horizontal extent), or None. Otherwise the pose the
    vision system returns and the part-frame poses derived here disagree: the part lands turned."""
    low, high = local_vertices.min(axis=0), local_vertices.max(axis=0)
    extent, centre = high - low, (high + low) / 2
    if extent[0] + 1e-9 < extent[1]:
        return (
            f"part {part_id!r} is localised, but its x extent ({extent[0] * 1000:.1f} mm) is shorter than its "
            f"y extent ({extent[1] * 1000:.1f} mm): the localisation frame puts x along the longest horizontal "
            f"extent (docs/cell.md, 'Localisation frame'); {fix_axis}"
        )
    if np.linalg.norm(centre) > 1e-4:
        offset = (np.round(-centre * 1000, 1) + 0.0).tolist()
        return (
            f"part {part_id!r} is localised, but its frame's origin is {offset} mm "
            "from the centre of its bounding box; the localisation frame has its origin there (docs/cell.md, "
            f"'Localisation frame'): {fix_origin}"
        )
    return None


def recipe_skill(
    order: int, skill_type: str, part: str, targets: Any, parameters: Mapping[str, Any], doc: str = ""
) -> dict[str, Any]:
    """One recipe skill entry, the same shape from every route."""
    return {
        "order": order,
        "type": skill_type,
        "part": part,
        "targets": list(targets) if isinstance(targets, list | tuple) else targets,
        "parameters": dict(parameters),
        **({"doc": doc} if doc else {}),
    }


def recipe_document(
    task: str, cell: str, skills: list[dict[str, Any]], doc: str, tolerances: Any = None
) -> dict[str, Any]:
    """The control recipe (``actgen-recipe/1``), floats rounded; validated by the caller."""
    recipe = {
        "format": FORMAT,
        "task": task,
        "cell": cell,
        "units": dict(UNITS),
        "doc": doc,
        "skills": round_floats(skills, DECIMALS),
    }
    if tolerances:  # per placed part; checked with the recipe (schema, and that each part is placed)
        recipe["tolerances"] = tolerances
    return recipe
