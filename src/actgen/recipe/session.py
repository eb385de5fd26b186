"""``actgen recipe make``: a session file (the headless stand-in for the paper's CAD GUI and its
collaborative programming) becomes a control recipe.

A session names the task, the cell file, part geometry, the assembly's instances and the skill
sequence; each skill's parameters are literals or specs (``actgen.recipe.session_specs``) that
derive poses, paths and feature sets from geometry, the cell and tracked-pointer measurements.
``templates`` hold parameter sets shared by several skills (YAML anchors are refused). Every
problem is collected with its line; the recipe is validated against the library before returning.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from actgen.cell import Cell, load_cell
from actgen.errors import Diagnostic, InputError, ModelError, SourceLocation
from actgen.geometry.part import PartGeometry
from actgen.library import Library
from actgen.loaders.documents import read_yaml_mapping
from actgen.loaders.yaml_tree import YList, YMap, plain
from actgen.recipe.derivation import recipe_document, recipe_skill
from actgen.recipe.session_parts import (
    GEOMETRY_READERS,
    Instance,
    SessionProblem,
    allowed_keys,
    mapping,
    read_instances,
)
from actgen.recipe.session_specs import SkillScope
from actgen.recipe.session_tree import CONTROL_KEYS, control_items, uses_control
from actgen.recipe.tree import FORMAT_V2
from actgen.recipe.validate import RecipeCheck, check_recipe

SESSION_FORMAT = "actgen-session/1"
TOP_KEYS = ("session", "task", "cell", "doc", "parts", "instances", "templates", "skills", "tolerances")
SKILL_KEYS = ("template", "type", "part", "targets", "order", "doc", "parameters", *CONTROL_KEYS)


def read_session(path: str | Path) -> YMap:
    return read_yaml_mapping(path, "session file")


def step_loader(step: str | Path | None) -> Callable[[], dict[str, PartGeometry]]:
    """Part geometry from a STEP file, through the reader ``actgen.cad`` registers (read once, when asked for)."""

    def load() -> dict[str, PartGeometry]:
        if step is None:
            raise SessionProblem("an instance asks for STEP geometry; run 'actgen recipe make' with --step FILE")
        reader = GEOMETRY_READERS.get("step")
        if reader is None:
            raise SessionProblem(
                "--step needs actgen.cad, which registers the STEP geometry reader; import actgen.cad.step_reader"
            )
        return reader(step)

    cache: dict[str, dict[str, PartGeometry]] = {}
    return lambda: cache.setdefault("parts", load())


def make_recipe(session_path: str | Path, library: Library, step: str | Path | None = None) -> RecipeCheck:
    """The recipe a session describes, checked against ``library``; problems raise ModelError."""
    name = str(session_path)
    tree = read_session(session_path)
    problems: list[Diagnostic] = []

    def problem(exc: SessionProblem, element: str | None, line: int | None) -> None:
        problems.append(Diagnostic("session", str(exc), SourceLocation(name, exc.line or line), element))

    try:
        allowed_keys(tree, TOP_KEYS, "a session")
        if tree.get("session") != SESSION_FORMAT:
            raise SessionProblem(f"'session' must be {SESSION_FORMAT!r}", tree.line_of("session"))
        for key in ("task", "cell", "instances", "skills"):
            if key not in tree:
                raise SessionProblem(f"missing required key {key!r}", tree.line)
        base = Path(session_path).parent
        cell = _cell(base / str(tree["cell"]), tree.line_of("cell"))
        instances = read_instances(tree, cell, base, step_loader(step))
    except SessionProblem as exc:
        problem(exc, None, tree.line)
        raise ModelError(problems) from None
    templates = _overlay(None, tree.get("templates"), tree.line_of("templates"))
    raw_skills = tree["skills"]
    if not isinstance(raw_skills, YList) or not raw_skills:
        raise ModelError(
            [Diagnostic("session", "'skills' must be a non-empty list", SourceLocation(name, tree.line_of("skills")))]
        )
    skills, made = [], []
    for index, raw in enumerate(raw_skills):
        element = f"skills[{index}]"
        try:
            skills.append(_skill(raw, index, templates, instances, cell, element, problem))
            made.append((raw, skills[-1]))
        except SessionProblem as exc:
            problem(exc, element, raw_skills.line_of(index))
    control = _control_tree(raw_skills, made, skills, templates, instances, cell, problem)
    if problems:
        raise ModelError(problems)
    tolerances = plain(tree["tolerances"]) if "tolerances" in tree else None
    recipe = recipe_document(tree["task"], cell.cell, skills, str(tree.get("doc", "")), tolerances)
    if control is not None:  # retry / fallback in the session: a version-2 recipe (docs/tasks.md)
        recipe["format"], recipe["tree"] = FORMAT_V2, control
    return check_recipe(recipe, library, f"{name} (generated recipe)")


def _control_tree(
    raw_skills: YList,
    made: list,
    skills: list[dict[str, Any]],
    templates: YMap,
    instances: dict[str, Instance],
    cell: Cell,
    problem: Callable[[SessionProblem, str | None, int | None], None],
) -> dict[str, Any] | None:
    """The tree of a session whose entries say ``retry`` or ``fallback`` (``session_tree``); the
    fallbacks' skills are appended to ``skills``."""
    if not uses_control(list(raw_skills)):
        return None

    def make(entry: Any, order: int, part: str) -> dict[str, Any]:
        alternative = _overlay(YMap({"part": part, "order": order}), entry, getattr(entry, "line", None))
        skill = _skill(alternative, order - 1, templates, instances, cell, f"fallback of order {order}", problem)
        skills.append(skill)
        return skill

    orders = iter(range(max((s["order"] for s in skills), default=0) + 1, 10**6))
    try:
        return {"sequence": control_items(made, make, lambda: next(orders))}
    except SessionProblem as exc:
        problem(exc, "skills", exc.line)
        return None


def _cell(path: Path, line: int) -> Cell:
    try:
        return load_cell(path)
    except ModelError:
        raise  # problems inside the cell file name its own lines
    except InputError as exc:
        raise SessionProblem(str(exc), line) from None


def _overlay(base: Any, top: Any, line: int | None) -> YMap:
    """``top`` over ``base`` (a skill over its template), keeping each key's line."""
    base = mapping(base, "a mapping", line) if base is not None else YMap()
    top = mapping(top, "a mapping", line) if top is not None else YMap()
    merged = YMap({**base, **top})
    merged.line = top.line or base.line or (line or 0)
    merged.key_lines = {**getattr(base, "key_lines", {}), **getattr(top, "key_lines", {})}
    return merged


def _skill(
    raw: Any,
    index: int,
    templates: YMap,
    instances: dict[str, Instance],
    cell: Cell,
    element: str,
    problem: Callable[[SessionProblem, str | None, int | None], None],
) -> dict[str, Any]:
    """One recipe skill from a session entry over its template; parameter problems are collected."""
    entry = mapping(raw, "a skill", None)
    allowed_keys(entry, SKILL_KEYS, "a skill")
    template = None
    if "template" in entry:
        if entry["template"] not in templates:
            raise SessionProblem(
                f"no template {entry['template']!r}; templates: {', '.join(templates) or 'none'}",
                entry.line_of("template"),
            )
        template = mapping(templates[entry["template"]], "a template", templates.line)
        allowed_keys(
            template, tuple(k for k in SKILL_KEYS if k not in ("template", "order", *CONTROL_KEYS)), "a template"
        )
    merged = _overlay(template, entry, entry.line)
    for key in ("type", "part"):
        if key not in merged:
            raise SessionProblem(f"skill needs {key!r}", entry.line)
    specs = _overlay((template or {}).get("parameters"), entry.get("parameters"), entry.line)
    part = str(merged["part"])
    scope = SkillScope(instances, cell, part, specs)
    parameters: dict[str, Any] = {}
    for name in specs:
        try:
            parameters[name] = scope.resolve(name, specs.line_of(name))
        except SessionProblem as exc:
            problem(exc, f"{element}.parameters.{name}", specs.line_of(name))
    targets = merged.get("targets", [part])
    return recipe_skill(
        merged.get("order", index + 1),
        merged["type"],
        part,
        targets,
        parameters,
        str(merged["doc"]) if merged.get("doc") else "",
    )
