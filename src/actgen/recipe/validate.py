"""Validate a control recipe against a model library, reporting every problem by JSON path.

Checks: the document shape (format, units, ids, finite numbers), skill types that exist and are
skills, unique order numbers, each skill's parameters (known names, required ones present, the
declared types, and the types every activity the value is passed down to expects: what the
composite skills' parts need), feature sets that belong to the skill's part or targets, output
references to earlier skills, and, when the recipe's task is in the library, that the skill
sequence is the task's. Non-unit quaternions are normalised with a warning. With a cell, what the
cell would refuse or contradict (``cell_checks``): the feature sets' nominal poses against the
parts' starts, and the linear motions on the cell's arm (wrist singularity, points out of reach).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from actgen.cell import Cell
from actgen.errors import Diagnostic, ModelError, Severity, has_errors
from actgen.library import Library
from actgen.model.elements import Activity, EdgeKind, Layer, NodeKind
from actgen.model.types import ValueType, parse_type
from actgen.recipe.cell_checks import check_on_cell
from actgen.recipe.model import OutputRef, Recipe, RecipeHeader, RecipeSkill
from actgen.recipe.placement import placing_skills
from actgen.recipe.source import Findings, LineIndex, PathParts, read_json_document
from actgen.recipe.tree import FORMAT_V2
from actgen.recipe.tree_check import check_task_tree
from actgen.recipe.values import check_pose, check_pose_list, check_value, is_output_ref

MAX_CALL_DEPTH = 32


@dataclass
class RecipeCheck:
    """The outcome of a validation: the (normalised) recipe when there are no errors, and findings."""

    recipe: Recipe | None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.WARNING]

    def raise_for_errors(self) -> Recipe:
        if not self.ok or self.recipe is None:
            raise ModelError([d for d in self.diagnostics if d.severity is Severity.ERROR])
        return self.recipe


def load_recipe(path: str | Path, library: Library, cell: Cell | None = None) -> RecipeCheck:
    """Read and check a recipe file (an unreadable or malformed file raises ModelError); with a
    ``cell``, also its linear motions on that cell's arm (``wrist_check``)."""
    document, lines = read_json_document(path)
    return check_recipe(document, library, str(path), lines, cell)


def check_recipe(
    document: Any,
    library: Library,
    source: str = "<recipe>",
    lines: LineIndex | None = None,
    cell: Cell | None = None,
) -> RecipeCheck:
    findings = Findings(source, lines)
    if not isinstance(document, dict):
        findings.error([], "bad-type", "a recipe is a JSON object")
        return RecipeCheck(None, findings.diagnostics)
    data = copy.deepcopy(document)
    header = {k: v for k, v in data.items() if k not in ("skills", "tree")}
    try:
        RecipeHeader.model_validate(header)
    except ValidationError as exc:
        findings.pydantic([], exc)
    skills = data.get("skills")
    if not isinstance(skills, list) or not skills:
        findings.error(
            ["skills"], "missing-field" if skills is None else "bad-type", "a recipe needs a non-empty list 'skills'"
        )
        skills = []
    _SkillChecks(library, findings, skills).run()
    if data.get("format") == FORMAT_V2:
        if "tree" not in data:
            findings.error([], "missing-field", "a version-2 recipe needs 'tree' (docs/tasks.md)")
    elif "tree" in data:
        findings.error(
            ["tree"], "unknown-field", f"'tree' needs format {FORMAT_V2!r} (version 1 recipes are a sequence)"
        )
    elif isinstance(data.get("task"), str):
        _check_task_sequence(library, data["task"], skills, findings)
    check_task_tree(library, findings, data, skills)
    _check_tolerances(library, data.get("tolerances"), skills, findings)
    if cell is not None and not findings.has_errors:  # a well-formed recipe in the cell: poses, motions on its arm
        check_on_cell(library, findings, data, cell)
    if findings.has_errors:
        return RecipeCheck(None, findings.diagnostics)
    return RecipeCheck(Recipe.model_validate(data), findings.diagnostics)


class _SkillChecks:
    def __init__(self, library: Library, findings: Findings, skills: list[Any]):
        self.library = library
        self.findings = findings
        self.skills = skills
        self.by_order: dict[int, Activity | None] = {}
        self.wanted: dict[tuple[str, str], list[ValueType]] = {}

    def run(self) -> None:
        for raw in self.skills:
            if isinstance(raw, dict) and _is_order(raw.get("order")) and isinstance(raw.get("type"), str):
                activity = self.library.activities.get(raw["type"])
                self.by_order.setdefault(raw["order"], activity if activity and activity.layer is Layer.SKILL else None)
        seen: dict[int, int] = {}
        for index, raw in enumerate(self.skills):
            path: list[str | int] = ["skills", index]
            if not isinstance(raw, dict):
                self.findings.error(path, "bad-type", "a skill is a JSON object")
                continue
            try:
                RecipeSkill.model_validate(raw)
            except ValidationError as exc:
                self.findings.pydantic(path, exc)
            order = raw.get("order")
            if _is_order(order):
                if order in seen:
                    self.findings.error(
                        [*path, "order"],
                        "duplicate-order",
                        f"order number {order} is also used by skills[{seen[order]}]",
                    )
                else:
                    seen[order] = index
            activity = self._skill_activity(raw.get("type"), [*path, "type"])
            if activity is not None and isinstance(raw.get("parameters", {}), dict):
                self._parameters(raw, activity, path)

    def _skill_activity(self, name: Any, path: PathParts) -> Activity | None:
        if not isinstance(name, str):
            return None
        activity = self.library.activities.get(name)
        skills = sorted(a.name for a in self.library.by_layer(Layer.SKILL))
        if activity is None:
            self.findings.error(
                path, "unknown-skill", f"unknown skill {name[:80]!r}; known skills: {', '.join(skills) or 'none'}"
            )
            return None
        if activity.layer is not Layer.SKILL:
            self.findings.error(
                path,
                "not-a-skill",
                f"{name!r} is a {activity.layer.value}, not a skill; known skills: {', '.join(skills)}",
            )
            return None
        return activity

    def _parameters(self, raw: dict[str, Any], activity: Activity, path: list[str | int]) -> None:
        parameters = raw.get("parameters", {})
        where = [*path, "parameters"]
        for name in parameters:
            if name not in activity.parameter_map:
                known = ", ".join(activity.parameter_map) or "none"
                self.findings.error(
                    [*where, name],
                    "unknown-parameter",
                    f"skill {activity.name!r} has no parameter {name!r}; its parameters: {known}",
                )
        for param in activity.parameters:
            if param.name not in parameters:
                if not param.has_default:
                    self.findings.error(
                        where,
                        "missing-parameter",
                        f"missing required parameter {param.name!r} ({param.type}) of skill {activity.name!r}",
                    )
                continue
            value = parameters[param.name]
            expected = parse_type(param.type) or ValueType.ANY
            if is_output_ref(value):
                self._output_ref(value, expected, raw.get("order"), [*where, param.name])
                continue
            key = (activity.name, param.name)
            if key not in self.wanted:  # the same for every skill of this type: computed once per recipe
                self.wanted[key] = _wanted_types(self.library, activity, param.name, expected)
            for wanted in self.wanted[key]:
                check_value(value, wanted, [*where, param.name], self.findings)
            if expected is ValueType.FEATURES and isinstance(value, dict):
                self._feature_part(value, raw, [*where, param.name])

    def _feature_part(self, value: dict[str, Any], raw: dict[str, Any], path: PathParts) -> None:
        owners = [raw.get("part"), *_targets(raw.get("targets"))]
        part = value.get("part")
        if isinstance(part, str) and part not in owners:
            self.findings.error(
                [*path, "part"],
                "feature-part",
                f"feature set is for {part!r}, which is not this skill's part or a target",
            )

    def _output_ref(self, value: dict[str, Any], expected: ValueType, order: Any, path: PathParts) -> None:
        try:
            OutputRef.model_validate({k: v for k, v in value.items() if k != "local"})
        except ValidationError as exc:
            self.findings.pydantic(path, exc)
            return
        source = value["output_of"]
        where = [*path, "output_of"]
        if not _is_order(order) or source["order"] >= order or source["order"] not in self.by_order:
            self.findings.error(
                [*where, "order"],
                "bad-reference",
                f"output_of refers to order {source['order']}, which is not a skill that runs before this one",
            )
            return
        activity = self.by_order[source["order"]]
        if activity is None:
            return
        output = activity.output_map.get(source["output"])
        if output is None:
            known = ", ".join(activity.output_map) or "none"
            self.findings.error(
                [*where, "output"],
                "bad-reference",
                f"skill {activity.name!r} has no output {source['output']!r}; its outputs: {known}",
            )
            return
        produced = parse_type(output.type) or ValueType.ANY
        local = value.get("local")
        if local is not None:
            if produced not in (ValueType.POSE, ValueType.ANY):
                self.findings.error(
                    [*path, "local"],
                    "bad-reference",
                    f"'local' needs a Pose output as its frame, but {source['output']!r} is {output.type}",
                )
                return
            (check_pose_list if isinstance(local, list) else check_pose)(local, [*path, "local"], self.findings)
            produced = ValueType.POSE_LIST if isinstance(local, list) else ValueType.POSE
        if not _compatible(produced, expected):
            self.findings.error(
                path, "bad-type", f"output_of gives a {produced.value}, but the parameter is {expected.value}"
            )


def _is_order(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _targets(value: Any) -> list[str]:
    if isinstance(value, str):
        return [t.strip() for t in value.split(";")]
    return [t for t in value if isinstance(t, str)] if isinstance(value, list) else []


def _compatible(produced: ValueType, expected: ValueType) -> bool:
    if ValueType.ANY in (produced, expected) or produced is expected:
        return True
    return produced is ValueType.INT and expected is ValueType.FLOAT


def _wanted_types(library: Library, activity: Activity, name: str, declared: ValueType) -> list[ValueType]:
    """The declared type, plus the types of every callee parameter the value reaches, if sharper."""
    wanted = [declared]
    for used in parameter_uses(library, activity, name):
        if used not in wanted and used is not ValueType.ANY and declared is ValueType.ANY:
            wanted.append(used)
    if len(wanted) > 1 and ValueType.ANY in wanted:
        wanted.remove(ValueType.ANY)
    return wanted


def parameter_uses(library: Library, activity: Activity, name: str, depth: int = 0) -> list[ValueType]:
    """Types of the callee parameters that parameter ``name`` of ``activity`` is passed to, recursively."""
    if depth > MAX_CALL_DEPTH:
        return []
    fed: list[tuple[str, str]] = [(n.id, arg) for n in activity.calls() for arg, v in n.args.items() if v == f"${name}"]
    fed += [
        (e.target, e.target_pin)
        for e in activity.edges
        if e.kind is EdgeKind.OBJECT and e.source == f"${name}" and e.target_pin and e.target in activity.node_map
    ]
    uses: list[ValueType] = []
    for node_id, arg in fed:
        callee = library.callee(activity.node(node_id))
        param = callee.parameter_map.get(arg) if callee else None
        if callee is None or param is None:
            continue
        uses.append(parse_type(param.type) or ValueType.ANY)
        uses += parameter_uses(library, callee, arg, depth + 1)
    return uses


def task_skill_sequence(task: Activity) -> list[str] | None:
    """The behaviours a linear task calls, in control-flow order; None if the task branches."""
    initial = [n for n in task.nodes if n.kind is NodeKind.INITIAL]
    if len(initial) != 1:
        return None
    sequence: list[str] = []
    node, visited = initial[0], set()
    while node.kind not in (NodeKind.FINAL, NodeKind.FLOW_FINAL):
        if node.id in visited:
            return None
        visited.add(node.id)
        if node.kind is NodeKind.CALL and node.behavior:
            sequence.append(node.behavior)
        control = [e for e in task.outgoing(node.id) if e.kind is EdgeKind.CONTROL]
        if len(control) != 1 or control[0].target not in task.node_map:
            return None
        node = task.node(control[0].target)
    return sequence


def _check_tolerances(library: Library, tolerances: Any, skills: list[Any], findings: Findings) -> None:
    """A tolerance is for a part some skill places (its shape is the header model's job)."""
    if not isinstance(tolerances, dict):
        return
    placed = placing_skills([s for s in skills if isinstance(s, dict)], library)
    for part in tolerances:
        if part not in placed:
            known = ", ".join(sorted(placed)) or "none"
            findings.error(
                ["tolerances", part],
                "unplaced-part",
                f"tolerance for {part[:80]!r}, which no skill of the recipe places (the part of a skill that releases "
                "it); "
                f"placed parts: {known}",
            )


def _check_task_sequence(library: Library, task_name: str, skills: list[Any], findings: Findings) -> None:
    task = library.activities.get(task_name)
    if task is None or task.layer is not Layer.TASK:
        findings.warning(
            ["task"],
            "unknown-task",
            f"task {task_name[:80]!r} is not a task in the library; the skill sequence is not checked against it",
        )
        return
    expected = task_skill_sequence(task)
    if expected is None:
        findings.warning(
            ["task"],
            "task-not-linear",
            f"task {task_name!r} is not a linear sequence of skills; the sequence is not checked",
        )
        return
    ordered = sorted((s for s in skills if isinstance(s, dict) and _is_order(s.get("order"))), key=lambda s: s["order"])
    actual = [s.get("type") for s in ordered]
    if actual != expected:
        position = next(
            (i for i, (a, b) in enumerate(zip(actual, expected)) if a != b), min(len(actual), len(expected))
        )
        findings.error(
            ["skills"],
            "task-mismatch",
            f"the skills in order are {actual} but task {task_name!r} calls {expected} (first difference at position "
            f"{position + 1})",
        )
