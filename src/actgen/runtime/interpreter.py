"""The task interpreter: run a valid control recipe skill by skill through the executor.

Skills run in order; each skill's activity is executed with the recipe's parameters as inputs
and the backend's device handler. Values written ``{"output_of": ...}`` are filled from earlier
skills' outputs (a localised pose becomes the frame of the next pick's poses). The run stops at
the first failed skill (a run that did not complete, an ``ok`` or ``found`` output that is not
true, a device error), asks the backend to stop safely, and reports every skill: what ran, what
failed and why, and what was skipped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from actgen.errors import InputError
from actgen.library import Library
from actgen.recipe.model import Recipe, RecipeSkill
from actgen.runtime.backends import Backend, SkillOutcome
from actgen.semantics import DEFAULT_MAX_STEPS, DeviceError
from actgen.wire.outputs import OutputReferenceError
from actgen.wire.outputs import resolve_parameters as resolve_references

# Outputs by which a skill says whether it did its job; one that is not true fails the skill.
SUCCESS_OUTPUTS = ("ok", "found")


class SkillStatus(str, Enum):
    """The one status vocabulary of a skill on every route."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"
    SKIPPED = "skipped"


@dataclass
class SkillReport:
    """One skill's outcome. ``seconds`` is simulated time (the skill's makespan on the backend's
    clock), the same meaning as in ``--via-controller`` runs; ``wall_seconds`` is real time."""

    order: int
    type: str
    part: str
    status: SkillStatus
    seconds: float | None = 0.0  # None: the cell could not tell its clock
    message: str = ""
    outputs: dict[str, Any] = field(default_factory=dict)
    wall_seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "order": self.order,
            "type": self.type,
            "status": self.status.value,
            "seconds": None if self.seconds is None else round(self.seconds, 6),
            "wall_seconds": round(self.wall_seconds, 4),
            "message": self.message,
        }


@dataclass
class RunReport:
    skills: list[SkillReport]

    @property
    def succeeded(self) -> bool:
        return all(s.status is SkillStatus.SUCCEEDED for s in self.skills)

    @property
    def status(self) -> str:
        return "succeeded" if self.succeeded else "failed"

    @property
    def seconds(self) -> float:
        return sum(s.seconds for s in self.skills if s.seconds is not None)

    @property
    def failure(self) -> SkillReport | None:
        return next((s for s in self.skills if s.status is SkillStatus.FAILED), None)

    def to_json(self) -> dict[str, Any]:
        return {"status": self.status, "skills": [s.to_json() for s in self.skills]}


def resolve_parameters(skill: RecipeSkill, produced: Mapping[int, Mapping[str, Any]]) -> dict[str, Any]:
    """The skill's inputs, with output references replaced by earlier skills' values
    (``actgen.wire.outputs``, the generated controller's resolution too); one that cannot be
    filled is an ``InputError``, which fails the skill."""
    try:
        return resolve_references(skill.parameters, produced)
    except OutputReferenceError as exc:
        raise InputError(str(exc)) from None


def run_skill(
    library: Library,
    skill: RecipeSkill,
    backend: Backend,
    inputs: dict[str, Any],
    seed: int = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    interrupt: Callable[[], None] | None = None,
) -> SkillReport:
    """Run one skill on ``backend``: the seam every route, task tree, sweep and OPC UA call uses.

    ``inputs`` are resolved (``resolve_parameters``). The skill fails when the backend refuses
    (``DeviceError``, ``InputError``), when its activity does not complete, or when it reports an
    ``ok``/``found`` output that is not true. ``interrupt`` is set as the backend's cancellation
    hook while the skill runs (``Backend.set_interrupt``): it may block (suspend) or raise
    ``DeviceError`` (halt). ``begin_skill``/``end_skill`` are called around it."""
    report = SkillReport(skill.order, skill.type, skill.part, SkillStatus.FAILED)
    backend.begin_skill(skill)
    if interrupt is not None:
        backend.set_interrupt(interrupt)
    begun = time.perf_counter()
    try:
        outcome = backend.run_skill(library, skill, inputs, seed, max_steps)
    except (DeviceError, InputError) as exc:
        outcome = SkillOutcome(False, message=str(exc), seconds=None if backend.clock == "wall" else 0.0)
    finally:
        report.wall_seconds = time.perf_counter() - begun
        if interrupt is not None:
            backend.set_interrupt(None)
    report.seconds = report.wall_seconds if backend.clock == "wall" and outcome.seconds is None else outcome.seconds
    report.outputs, report.message = outcome.outputs, outcome.message
    if outcome.completed:
        _judge_outputs(library, skill, report)
    backend.end_skill(skill, report)
    return report


def _judge_outputs(library: Library, skill: RecipeSkill, report: SkillReport) -> None:
    """A completed skill succeeds unless an ``ok``/``found`` output says otherwise (missing: failed)."""
    activity = library.get(skill.type)
    for flag in SUCCESS_OUTPUTS:
        if flag in activity.output_map and report.outputs.get(flag) is not True:
            report.message = f"skill reported {flag} = {report.outputs.get(flag)!r}"
            return
    report.status = SkillStatus.SUCCEEDED


def run_recipe(
    recipe: Recipe,
    library: Library,
    backend: Backend,
    seed: int = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    on_skill: Callable[[SkillReport], None] | None = None,
    interrupt: Callable[[], None] | None = None,
) -> RunReport:
    """The one skill loop of every route: run a recipe ``actgen.recipe.check_recipe`` accepted,
    skill by skill in order (``run_skill``); stop at the first failure (``backend.safe_stop``)
    and skip the rest. ``on_skill`` hears each skill's report as it finishes. A recipe with a
    task tree follows its tree instead (``actgen.runtime.tree_run``, docs/tasks.md)."""
    if recipe.tree is not None:
        from actgen.runtime.tree_run import run_tree  # builds on this module's run_skill (same package)

        return run_tree(recipe, library, backend, seed, max_steps, on_skill=on_skill, interrupt=interrupt)  # type: ignore[return-value]
    reports: list[SkillReport] = []
    produced: dict[int, dict[str, Any]] = {}
    failed = False
    for skill in recipe.ordered():
        if failed:
            report = SkillReport(
                skill.order, skill.type, skill.part, SkillStatus.SKIPPED, message="not run: an earlier skill failed"
            )
        else:
            try:
                inputs = resolve_parameters(skill, produced)
            except InputError as exc:
                report = SkillReport(skill.order, skill.type, skill.part, SkillStatus.FAILED, message=str(exc))
            else:
                report = run_skill(library, skill, backend, inputs, seed, max_steps, interrupt)
            produced[skill.order] = report.outputs
            if report.status is SkillStatus.FAILED:
                failed = True
                backend.safe_stop(f"skill {skill.order} ({skill.type}) failed: {report.message}")
        reports.append(report)
        if on_skill is not None:
            on_skill(report)
    return RunReport(reports)
