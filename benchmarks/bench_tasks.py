"""Task trees: validate and verify a 500-skill recipe with 50 retries and 20 parallel blocks
(goal < 1 s), against the same 500 skills as a linear recipe measured in the same run.

Run: .venv/bin/python benchmarks/bench_tasks.py. "validate" is ``check_recipe`` (shape,
parameters, the tree, pre/postconditions along it); "verify" compiles the tree to a task
activity and runs the verifier on it (``actgen recipe compile`` + ``actgen verify``). Times are
this process's CPU time (``time.process_time``, best of three): on a shared machine wall time
mostly measures the neighbours. Each retry compiles to one loop with a counter (docs/tasks.md),
so the activity grows with the skills, not with the attempts.
"""

from __future__ import annotations

import copy
import json
import time
from pathlib import Path

from actgen.library import Library
from actgen.recipe import check_recipe
from actgen.recipe.tree_compile import library_with_task, recipe_activities
from actgen.verify import verify_activity

MODELS = Path(__file__).resolve().parents[1] / "activity_models"
GOAL = 1.0  # s, validate + verify of the 500-skill tree
UNITS, PAIRS, RETRIED_PAIRS = 20, 200, 10  # 20 x 5 skills + 200 x 2 = 500; 20 x 2 + 10 = 50 retries; 20 parallel blocks


def big_tree(shipped: dict) -> dict:
    """The shipped tree's unit (retried pick, parallel place + localise, retried pick, place) 20 times,
    then 200 pick/place pairs, 10 of them with a retried pick."""
    by_order = {s["order"]: s for s in shipped["skills"]}
    skills, tree = [], []

    def add(template: int, refs: dict[int, int] | None = None) -> int:
        skill = copy.deepcopy(by_order[template])
        skill["order"] = len(skills) + 1
        for value in skill["parameters"].values():
            if isinstance(value, dict) and "output_of" in value:
                value["output_of"]["order"] = refs[value["output_of"]["order"]]
        skills.append(skill)
        return skill["order"]

    for _ in range(UNITS):
        pick = add(1)
        place, locate = add(2), add(3)
        second = add(4, {3: locate})
        tree += [
            {"retry": {"times": 3, "do": {"skill": pick}}},
            {"parallel": {"branches": [{"skill": place}, {"skill": locate}]}},
            {"retry": {"times": 3, "do": {"skill": second}}},
            {"skill": add(5)},
        ]
    for k in range(PAIRS):
        pick = add(6)
        tree += [
            {"retry": {"times": 2, "do": {"skill": pick}}} if k < RETRIED_PAIRS else {"skill": pick},
            {"skill": add(8)},
        ]
    return dict(shipped, skills=skills, tree={"sequence": tree})


def linear(recipe: dict) -> dict:
    """The same skills, run in order (a version-1 recipe)."""
    data = {k: v for k, v in recipe.items() if k != "tree"}
    return dict(data, format="actgen-recipe/1", task="long_shift")


def validate_and_verify(document: dict, library: Library, guards: str) -> tuple[float, float, str]:
    start = time.process_time()
    recipe = check_recipe(document, library).raise_for_errors()
    validated = time.process_time()
    activities = recipe_activities(recipe, library, "bench_tree")
    verdict = verify_activity(library_with_task(library, activities), "bench_tree", guards=guards).verdict
    return validated - start, time.process_time() - validated, verdict


def best(function, repeat: int = 3):
    results = [function() for _ in range(repeat)]
    return min(results, key=lambda r: r[0] + r[1])


def main() -> None:
    from goals import goal, seconds  # this folder's module

    library = Library.load(MODELS)
    shipped = json.loads((MODELS / "recipes" / "assembly_tasks.json").read_text())
    tree = big_tree(shipped)
    counts = json.dumps(tree["tree"])
    assert len(tree["skills"]) == 500 and counts.count('"retry"') == 50 and counts.count('"parallel"') == 20
    for guards in ("free", "auto"):  # free: outcomes as free choices (what a tree means); auto: the verifier's default
        lin_validate, lin_verify, lin_verdict = best(lambda g=guards: validate_and_verify(linear(tree), library, g))
        validate, verify, verdict = best(lambda g=guards: validate_and_verify(tree, library, g))
        total, reference = validate + verify, lin_validate + lin_verify
        print(f"--guards {guards}")
        verdicts = f"{verdict}; 50 retries, 20 parallel"
        linear_line = f"validate {lin_validate * 1e3:7.1f} ms  verify {lin_verify * 1e3:7.1f} ms  ({lin_verdict})"
        print(f"  linear 500 skills     {linear_line}")
        print(f"  tree 500 skills       validate {validate * 1e3:7.1f} ms  verify {verify * 1e3:7.1f} ms  ({verdicts})")
        print(f"  tree / linear ratio   {total / reference:5.2f}")
        verdict_goal = "ok" if total < GOAL else "SLOWER THAN GOAL"
        print(f"  tree validate+verify  {total:7.3f} s   ratio to goal {total / GOAL:5.2f}   {verdict_goal}")
        if guards == "auto":
            goal(
                "validate+verify 500-skill tree (50 retries, 20 parallel)",
                seconds(total),
                f"{seconds(reference)}: the same skills as a linear recipe",
                total / reference,
                "< 1 s CPU",
                total < GOAL,
            )


if __name__ == "__main__":
    main()
