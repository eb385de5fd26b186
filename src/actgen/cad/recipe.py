"""The control recipe from an annotated STEP file (paper, section IV.A, last step).

The skill annotations are read back from the file; each skill is parametrised one by one with
the session's rules for its type (its skill entry's ``parameters`` over them), on the geometry of
its target parts; entries with ``retry`` or ``fallback`` make the recipe's tree
(``actgen.recipe.session_tree``, as for every geometry source). The result is checked against
the task (same skills in the same order) and validated against the library by
``actgen.recipe``, so an invalid recipe is never written.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from actgen.cad.annotations import SkillAnnotation, plan_annotations, task_sequence
from actgen.cad.assembly import Assembly, read_assembly
from actgen.cad.geometry import CadPart, cad_parts
from actgen.cad.rules import Derivation, derive
from actgen.cad.session import Session, load_session
from actgen.cad.stepnotes import read_annotations
from actgen.cell import Cell, load_cell
from actgen.errors import InputError
from actgen.geometry import Pose
from actgen.loaders.yaml_tree import YMap
from actgen.recipe.derivation import recipe_document, recipe_skill
from actgen.recipe.session import register_annotated_route
from actgen.recipe.session_tree import control_tree
from actgen.recipe.tree import FORMAT_V2


def _nominal(cell: Cell) -> Any:
    """Where a part is expected at pick time: the cell part named like the instance, else its CAD pose."""
    starts = {p.id: Pose(p.start.position, p.start.quaternion) for p in cell.parts}
    return lambda part: starts.get(part.instance.instance, part.pose)


def library_path(session: Session) -> Path:
    if session.data.library:
        return session.resolve(session.data.library)
    return session.resolve(session.data.task).parent.parent


@dataclass
class DerivedTask:
    """Everything the recipe (and the picture) needs: the parts and each skill's derivation."""

    task: str
    cell: Cell
    parts: dict[str, CadPart]
    skills: list[tuple[SkillAnnotation, Derivation]]
    nominal: Any = None


def skill_plan(step_path: str | Path, session: Session, assembly: Assembly) -> tuple[str, list[SkillAnnotation]]:
    """The file's skill annotations, checked against the task's sequence."""
    task_name, steps = task_sequence(session.resolve(session.data.task), library_path(session))
    found = [f.annotation for f in read_annotations(assembly)]
    if not found:
        raise InputError(f"{step_path}: no skill annotations in the file; run 'actgen cad annotate' first")
    expected = [s.skill for s in steps]
    actual = [a.type for a in found]
    if actual != expected or [a.order for a in found] != list(range(1, len(found) + 1)):
        raise InputError(
            f"{step_path}: the annotated skills {actual} (orders {[a.order for a in found]}) "
            f"are not the sequence of task {task_name!r}: {expected}"
        )
    return task_name, found


def planned_skills(step_path: str | Path, session: Session, assembly: Assembly) -> tuple[str, list[SkillAnnotation]]:
    """The file's annotations, or (for a file not annotated yet) those the session's targets give."""
    if read_annotations(assembly):
        return skill_plan(step_path, session, assembly)
    task_name, steps = task_sequence(session.resolve(session.data.task), library_path(session))
    return task_name, plan_annotations(
        task_name, steps, session.data.targets, assembly, lambda node: str(session.line("targets", node))
    )


def derive_task(
    step_path: str | Path, session: Session, assembly: Assembly, plan: tuple[str, list[SkillAnnotation]]
) -> DerivedTask:
    """Each planned skill parametrised with its type's rules on its targets' geometry."""
    task_name, annotations = plan
    cell = load_cell(session.resolve(session.data.cell))
    parts: dict[str, CadPart] = {p.id: p for p in cad_parts(assembly)}
    nominal = _nominal(cell)
    skills = []
    known = {a.order for a in annotations}
    for order, entry in session.entries.items():
        if order not in known:
            raise InputError(
                f"{session.file.location(entry.line_of('order'))}: no annotated skill of order {order} in "
                f"{step_path}; its skills are {min(known, default=0)}..{max(known, default=0)}"
            )
    for annotation in annotations:
        targets = [parts[assembly.find(t, f"{step_path}: skill {annotation.order}").id] for t in annotation.targets]
        skills.append((annotation, _derive(session, annotation.type, annotation.order, False, targets, nominal)))
    return DerivedTask(task_name, cell, parts, skills, nominal)


def _derive(
    session: Session, skill_type: str, order: int, fallback: bool, targets: list[CadPart], nominal: Any
) -> Derivation:
    """One skill's parameters: its type's rules, its entry's (or fallback's) parameters over them."""
    rules = session.rules_for(skill_type, order, fallback)
    if rules is None:
        raise InputError(
            f"{session.line('rules')}: no rules for skill type {skill_type!r} "
            f"(skill {order}{', its fallback' if fallback else ''}); "
            f"rules exist for: {', '.join(session.rules) or 'none'}"
        )
    where = f"{session.path}: rules.{skill_type} (skill {order}{' fallback' if fallback else ''})"
    return derive(rules, targets, nominal, where)


def recipe_from_step(step_path: str | Path, session_path: str | Path) -> dict[str, Any]:
    """The recipe dict (not yet validated) that the annotated ``step_path`` and the session give."""
    session = load_session(session_path)
    assembly = read_assembly(step_path)
    derived = derive_task(step_path, session, assembly, skill_plan(step_path, session, assembly))
    made = []
    for annotation, derivation in derived.skills:
        entry = session.entries.get(annotation.order, YMap())
        targets = list(annotation.targets)
        doc = str(entry.get("doc", ""))
        made.append(
            (entry, recipe_skill(annotation.order, annotation.type, targets[0], targets, derivation.values, doc))
        )
    skills = [skill for _, skill in made]
    annotations = {a.order: a for a, _ in derived.skills}

    def fallback(entry: YMap, order: int, of: dict[str, Any]) -> dict[str, Any]:
        """The fallback of skill ``of``: on its targets, of its type unless it names another."""
        annotation = annotations[of["order"]]
        skill_type = str(entry.get("type", annotation.type))
        targets = [
            derived.parts[assembly.find(t, f"{step_path}: skill {annotation.order}").id] for t in annotation.targets
        ]
        values = _derive(session, skill_type, annotation.order, True, targets, derived.nominal).values
        doc = str(entry.get("doc", ""))
        skills.append(recipe_skill(order, skill_type, annotation.targets[0], list(annotation.targets), values, doc))
        return skills[-1]

    tree = control_tree(made, fallback)
    # tolerances per placed part are validated with the recipe (docs/recipe.md)
    recipe = recipe_document(
        derived.task,
        derived.cell.cell,
        skills,
        f"derived from the skill annotations of {Path(step_path).name}",
        session.data.tolerances or None,
    )
    if tree is not None:  # retry / fallback in the session's skill entries: a version-2 recipe (docs/tasks.md)
        recipe["format"], recipe["tree"] = FORMAT_V2, tree
    return recipe


def check_annotated(session_path: Path, library: Any, step: Path | None) -> Any:
    """The recipe of an annotated-STEP session checked against ``library`` (``RecipeCheck``): the
    route ``actgen.recipe.session.make_recipe`` takes for ``annotations: true``."""
    from actgen.recipe.validate import check_recipe

    if step is None:
        raise InputError(
            f"{session_path}: this session takes its skills from an annotated STEP file: give --step FILE.step "
            "or 'geometry: {step: FILE.step}' in the session"
        )
    return check_recipe(recipe_from_step(step, session_path), library, f"{step} (derived recipe)")


def make_recipe(step_path: str | Path | None, session_path: str | Path, library: str | Path | None = None) -> Any:
    """The recipe checked against the library (``actgen.recipe.validate.RecipeCheck``); without
    ``step_path`` an InputError says where to give the annotated STEP file."""
    from actgen.library import Library

    models = Library.load(library or library_path(load_session(session_path)))
    models.raise_for_errors()
    return check_annotated(Path(session_path), models, Path(step_path) if step_path else None)


register_annotated_route("step", check_annotated)  # the annotated-STEP source of actgen.recipe sessions
