"""``actgen recipe make``: a session file (the headless stand-in for the paper's CAD GUI and its
collaborative programming) becomes a control recipe: one entry, ``make_recipe``, for every source.

The session (``actgen.recipe.session_file``: one schema, ``actgen-session/2``) names the task,
the cell, the geometry (inline parts, OBJ meshes, STEP instances), the assembly's instances, the
rules per skill type and the skill sequence; each parameter is a literal or a spec
(``actgen.recipe.session_specs``) that derives poses, paths and feature sets from geometry, the
cell and tracked-pointer measurements. A skill's specs are its type's ``rules`` with the entry's
``parameters`` over them. Every problem is collected with its line; the recipe is validated
against the library before returning. Sessions whose skills are a STEP file's annotations are
made by the route ``actgen.cad.recipe`` registers (``ANNOTATED_ROUTES``), on the same engine.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from actgen.cell import Cell, load_cell
from actgen.errors import Diagnostic, InputError, ModelError, SourceLocation
from actgen.geometry.part import PartGeometry
from actgen.library import Library
from actgen.loaders.yaml_tree import YMap, plain
from actgen.recipe.derivation import recipe_document, recipe_skill
from actgen.recipe.session_file import overlay, read_session
from actgen.recipe.session_parts import GEOMETRY_READERS, Instance, SessionProblem, mapping, read_instances
from actgen.recipe.session_specs import SkillScope
from actgen.recipe.session_tree import control_tree
from actgen.recipe.tree import FORMAT_V2
from actgen.recipe.validate import RecipeCheck, check_recipe

Problem = Callable[[SessionProblem, str | None, int | None], None]
AnnotatedRoute = Callable[[Path, Library, Path | None], RecipeCheck]  # (session, library, STEP file) -> checked recipe
# Sessions whose skills are a STEP file's annotations are made above this package: ``actgen.cad.recipe``
# registers "step" here, as ``actgen.cad.step_reader`` registers its reader in ``GEOMETRY_READERS``.
ANNOTATED_ROUTES: dict[str, AnnotatedRoute] = {}


def register_annotated_route(kind: str, route: AnnotatedRoute) -> None:
    ANNOTATED_ROUTES[kind] = route


def step_loader(step: str | Path | None) -> Callable[[], dict[str, PartGeometry]]:
    """Part geometry from a STEP file, through the reader ``actgen.cad`` registers (read once, when asked for)."""

    def load() -> dict[str, PartGeometry]:
        if step is None:
            raise SessionProblem(
                "an instance asks for STEP geometry; give 'geometry: {step: FILE}' or run 'actgen recipe make' "
                "with --step FILE"
            )
        reader = GEOMETRY_READERS.get("step")
        if reader is None:
            raise SessionProblem(
                "--step needs actgen.cad, which registers the STEP geometry reader; import actgen.cad.step_reader"
            )
        return reader(step)

    cache: dict[str, dict[str, PartGeometry]] = {}
    return lambda: cache.setdefault("parts", load())


def make_recipe(session_path: str | Path, library: Library, step: str | Path | None = None) -> RecipeCheck:
    """The recipe a session describes, whatever its geometry source, checked against ``library``;
    problems raise ModelError. ``step`` (default: the session's ``geometry.step``) is the STEP file
    of ``step: true`` instances, or the annotated file of an ``annotations: true`` session."""
    session = read_session(session_path)
    if session.annotated:  # the sequence is the STEP file's annotations: the route actgen.cad registers
        route = ANNOTATED_ROUTES.get("step")
        if route is None:
            message = (
                "a session with 'annotations: true' needs the route actgen.cad registers; import actgen.cad.recipe"
            )
            raise ModelError(
                [Diagnostic("session", message, session.location(session.geometry.line_of("annotations")))]
            )
        return route(session.path, library, Path(step) if step else session.step())
    tree, name = session.tree, str(session_path)
    problems: list[Diagnostic] = []

    def problem(exc: SessionProblem, element: str | None, line: int | None) -> None:
        problems.append(Diagnostic("session", str(exc), SourceLocation(name, exc.line or line), element))

    try:
        base = session.path.parent
        cell = _cell(base / str(tree["cell"]), tree.line_of("cell"))
        parts = mapping(session.geometry.get("parts", YMap()), "parts", session.geometry.line_of("parts"))
        instances = read_instances(tree, parts, cell, base, step_loader(step or session.step()))
        rules = mapping(tree.get("rules", YMap()), "rules", tree.line_of("rules"))
    except SessionProblem as exc:
        problem(exc, None, tree.line)
        raise ModelError(problems) from None
    raw_skills = tree["skills"]
    made: list[tuple[YMap, dict[str, Any]]] = []
    for index, entry in enumerate(raw_skills):
        element = f"skills[{index}]"
        try:
            made.append((entry, _skill(entry, index + 1, rules, instances, cell, element, problem)))
        except SessionProblem as exc:
            problem(exc, element, raw_skills.line_of(index))
    skills = [skill for _, skill in made]

    def fallback(entry: YMap, order: int, of: dict[str, Any]) -> dict[str, Any]:
        keep = {"type": of["type"], "part": of["part"], "order": order}  # the entry's, unless the fallback says
        defaults = YMap({**keep, **({} if "part" in entry else {"targets": of["targets"]})})
        skill = _skill(
            overlay(defaults, entry, entry.line), order, rules, instances, cell, f"fallback {order}", problem
        )
        skills.append(skill)
        return skill

    control = None
    try:
        control = control_tree(made, fallback)
    except SessionProblem as exc:
        problem(exc, "skills", exc.line)
    if problems:
        raise ModelError(problems)
    tolerances = plain(tree["tolerances"]) if "tolerances" in tree else None
    recipe = recipe_document(tree["task"], cell.cell, skills, str(tree.get("doc", "")), tolerances)
    if control is not None:  # retry / fallback in the session: a version-2 recipe (docs/tasks.md)
        recipe["format"], recipe["tree"] = FORMAT_V2, control
    return check_recipe(recipe, library, f"{name} (generated recipe)")


def _cell(path: Path, line: int) -> Cell:
    try:
        return load_cell(path)
    except ModelError:
        raise  # problems inside the cell file name its own lines
    except InputError as exc:
        raise SessionProblem(str(exc), line) from None


def _skill(
    entry: YMap,
    order: int,
    rules: YMap,
    instances: dict[str, Instance],
    cell: Cell,
    element: str,
    problem: Problem,
) -> dict[str, Any]:
    """One recipe skill from a session entry: its type's rules, the entry's parameters over them."""
    for key in ("type", "part"):
        if key not in entry:
            raise SessionProblem(f"skill needs {key!r}", entry.line)
    skill_type = str(entry["type"])
    type_rules = None
    if skill_type in rules:
        type_rules = mapping(rules[skill_type], f"rules of {skill_type!r}", rules.line_of(skill_type))
    specs = overlay(type_rules, entry.get("parameters"), entry.line)
    part = str(entry["part"])
    scope = SkillScope(instances, cell, part, specs)
    parameters: dict[str, Any] = {}
    for name in specs:
        try:
            parameters[name] = scope.resolve(name, specs.line_of(name))
        except SessionProblem as exc:
            problem(exc, f"{element}.parameters.{name}", specs.line_of(name))
    return recipe_skill(
        entry.get("order", order),
        skill_type,
        part,
        entry.get("targets", [part]),
        parameters,
        str(entry["doc"]) if entry.get("doc") else "",
    )
