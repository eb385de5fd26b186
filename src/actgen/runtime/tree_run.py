"""The task-tree executor: run a recipe's tree (``actgen-recipe/2``, or a version-1 recipe as its
sequence) on a backend, skill by skill through the interpreter's ``run_skill`` seam.

Before each attempt the skill's preconditions (``actgen.recipe.conditions``) are checked on the
run's world state: one that does not hold fails the skill before any motion, with reason
``precondition``, and the fallback or retry around it decides what happens next. A succeeded
skill applies its postconditions. Every attempt is reported (``attempt`` counts them per skill)
with its reason when it failed; skills the tree never reached are ``skipped``. The run succeeds
when the tree's root succeeds: a failure a retry recovered from does not fail the run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from actgen.errors import InputError
from actgen.library import Library
from actgen.recipe.conditions import LOCALIZE_OPS, operations, skill_roles
from actgen.recipe.model import Recipe, RecipeSkill
from actgen.runtime.backends import Backend
from actgen.runtime.faults import Fault, with_faults
from actgen.runtime.interpreter import SkillReport, SkillStatus, resolve_parameters, run_skill
from actgen.semantics import DEFAULT_MAX_STEPS
from actgen.wire.taskwalk import TreeWalk, linear
from actgen.wire.worldstate import World


def failure_reason(report: SkillReport) -> str:
    """One word for why a skill failed (the message has the details)."""
    message = report.message
    if message.startswith("precondition"):
        return "precondition"
    if "timeout" in message:
        return "timeout"
    if "found" in message:  # a localisation that found nothing, or a skill's found = false
        return "not_found"
    if "reported ok" in message:
        return "outcome"
    if "produced no" in message:
        return "missing_input"
    return "device_error" if message else "failed"


@dataclass
class TreeRunReport:
    """A tree run: every attempt in the order it ran, then the skills never reached."""

    skills: list[SkillReport]
    ok: bool
    attempts: list[int] = field(default_factory=list)
    seconds_total: float = 0.0

    @property
    def succeeded(self) -> bool:
        return self.ok

    @property
    def status(self) -> str:
        return "succeeded" if self.ok else "failed"

    @property
    def seconds(self) -> float:
        return self.seconds_total

    @property
    def failure(self) -> SkillReport | None:
        if self.ok:
            return None
        failed = [s for s in self.skills if s.status is SkillStatus.FAILED]
        return failed[-1] if failed else None

    def summary(self) -> str:
        """``7/8 skill(s) succeeded (9 attempts, 2 failed)``: skills, not attempts, are counted."""
        done = len({s.order for s in self.skills if s.status is SkillStatus.SUCCEEDED})
        failed = sum(s.status is SkillStatus.FAILED for s in self.skills)
        return (
            f"{done}/{len({s.order for s in self.skills})} skill(s) succeeded "
            f"({sum(1 for a in self.attempts if a)} attempt(s), {failed} failed)"
        )

    def to_json(self) -> dict[str, Any]:
        rows = []
        for report, attempt in zip(self.skills, self.attempts):
            row = report.to_json() | {"attempt": attempt}
            if report.status is SkillStatus.FAILED:
                row["reason"] = failure_reason(report)
            rows.append(row)
        return {"status": self.status, "skills": rows}


class TreeRunner:
    """One run of one recipe's tree on one backend."""

    def __init__(
        self,
        recipe: Recipe,
        library: Library,
        backend: Backend,
        seed: int,
        max_steps: int,
        on_skill: Callable[[SkillReport], None] | None,
        interrupt: Callable[[], None] | None = None,
    ):
        self.recipe, self.library, self.backend = recipe, library, backend
        self.seed, self.max_steps, self.on_skill, self.interrupt = seed, max_steps, on_skill, interrupt
        self.ops: dict[str, set[str]] = {}
        self.world = World(lambda skill_type: skill_roles(library, skill_type, self.ops))
        self.produced: dict[int, dict[str, Any]] = {}
        self.reports: list[SkillReport] = []
        self.attempts: list[int] = []
        self.count: dict[int, int] = {}

    def run(self) -> TreeRunReport:
        skills = {s.order: s.model_dump(mode="json") for s in self.recipe.skills}
        tree = self.recipe.tree or linear(list(skills.values()))
        ok = TreeWalk(skills, self._attempt, self._condition).run(tree)
        per_order: dict[int, float] = {}
        for report in self.reports:
            per_order[report.order] = per_order.get(report.order, 0.0) + report.seconds
        seconds = tree_seconds(tree, per_order)
        for skill in self.recipe.ordered():
            if skill.order not in self.count:
                self.reports.append(
                    SkillReport(
                        skill.order,
                        skill.type,
                        skill.part,
                        SkillStatus.SKIPPED,
                        message="not run: the tree did not reach it",
                    )
                )
                self.attempts.append(0)
        if not ok:
            failure = next((r for r in reversed(self.reports) if r.status is SkillStatus.FAILED), None)
            reason = (
                f"skill {failure.order} ({failure.type}) failed: {failure.message}" if failure else "the task failed"
            )
            self.backend.safe_stop(reason)
        return TreeRunReport(self.reports, ok, self.attempts, seconds)

    def _condition(self, raw: Mapping[str, Any]) -> bool:
        return self.world.holds(raw, self.produced)

    def _attempt(self, raw: Mapping[str, Any]) -> bool:
        skill = RecipeSkill.model_validate(raw)
        self.count[skill.order] = self.count.get(skill.order, 0) + 1
        unmet = self.world.check(raw)
        if unmet:
            report = SkillReport(skill.order, skill.type, skill.part, SkillStatus.FAILED, message=unmet)
        else:
            report = self._execute(skill)
        self.produced[skill.order] = report.outputs
        self.world.ended(raw, report.status is SkillStatus.SUCCEEDED)
        self.reports.append(report)
        self.attempts.append(self.count[skill.order])
        if self.on_skill is not None:
            self.on_skill(report)
        return report.status is SkillStatus.SUCCEEDED

    def _execute(self, skill: RecipeSkill) -> SkillReport:
        try:
            inputs = resolve_parameters(skill, self.produced)
        except InputError as exc:
            return SkillReport(skill.order, skill.type, skill.part, SkillStatus.FAILED, message=str(exc))
        report = run_skill(self.library, skill, self.backend, inputs, self.seed, self.max_steps, self.interrupt)
        if (
            report.status is SkillStatus.FAILED
            and "produced nothing" in report.message
            and operations(self.library, self.library.activities.get(skill.type)) & LOCALIZE_OPS
        ):
            report.message = f"the localisation found no pose, so nothing downstream could run ({report.message})"
        return report


def tree_seconds(node: Mapping[str, Any], per_order: Mapping[int, float]) -> float:
    """The simulated time of a run: its skills' times added up, except that a parallel block
    takes as long as its longest branch (its branches hold different lanes)."""
    ((key, body),) = node.items()
    if key == "skill":
        return per_order.get(body, 0.0)
    if key == "parallel":
        return max(tree_seconds(b, per_order) for b in body["branches"])
    if key in ("sequence", "fallback"):
        return sum(tree_seconds(c, per_order) for c in body)
    if key == "invert":
        return tree_seconds(body, per_order)
    if key == "if":
        return sum(tree_seconds(body[k], per_order) for k in ("then", "else") if k in body)
    return tree_seconds(body["do"], per_order)  # retry, for_each: per_order already sums the attempts


def run_tree(
    recipe: Recipe,
    library: Library,
    backend: Backend,
    seed: int = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    faults: list[Fault] | None = None,
    on_skill: Callable[[SkillReport], None] | None = None,
    interrupt: Callable[[], None] | None = None,
) -> TreeRunReport:
    """Run a recipe that ``check_recipe`` accepted, following its tree (a version-1 recipe as its
    sequence); ``faults`` are injected through ``actgen.runtime.faults.with_faults``."""
    backend = with_faults(backend, faults, {s.order for s in recipe.skills})
    return TreeRunner(recipe, library, backend, seed, max_steps, on_skill, interrupt).run()
