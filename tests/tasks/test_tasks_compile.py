"""One semantics: a task tree compiles to a task activity that simulate and verify use unchanged."""

from __future__ import annotations

from tasks_paths import ROOT, TASKS_RECIPE

import forked_cli
from actgen.library import Library
from actgen.model.elements import NodeKind
from actgen.recipe import check_recipe
from actgen.recipe.source import Findings
from actgen.recipe.tree import parse_tree
from actgen.recipe.tree_compile import compile_tree, recipe_activities
from actgen.semantics import execute
from actgen.semantics.devices import DeviceHandler, OpRequest, OpResult
from actgen.verify import verify_activity


def with_task(library: Library, activity) -> Library:
    combined = Library()
    for existing in library.activities.values():
        combined._add(existing)
    combined._add(activity)
    combined.check()
    assert not [d for d in combined.diagnostics if d.activity == activity.name], combined.diagnostics
    return combined


class Scripted(DeviceHandler):
    """Nominal durations; the vacuum check answers from a script (True when it runs out)."""

    def __init__(self, grips: list[bool]):
        self.grips = list(grips)
        self.grip_checks = 0

    def run(self, request: OpRequest) -> OpResult:
        if request.op == "wait_input" and request.args.get("value") is True:
            self.grip_checks += 1
        if request.op == "wait_input":
            ok = self.grips.pop(0) if request.args.get("value") is True and self.grips else request.args.get("value")
            return OpResult(request.nominal_duration, {"ok": ok == request.args.get("value")})
        if request.op == "estimate_pose":
            return OpResult(request.nominal_duration, {"found": True, "pose": {"position": [0.5, 0.0, 0.0]}})
        if request.op in ("pose_in_frame", "path_in_frame"):
            from actgen.geometry import FRAME_OPS

            return OpResult(0.0, FRAME_OPS[request.op](request.args))
        return OpResult(request.nominal_duration)


def test_the_shipped_tree_compiles_to_a_sound_task(library, tasks):
    recipe = check_recipe(tasks, library).raise_for_errors()
    activities = recipe_activities(recipe, library, "assembly_tree")
    assert len(activities) == 1  # six top-level items: one activity
    activity = activities[0]
    combined = with_task(library, activity)
    result = verify_activity(combined, "assembly_tree")
    assert result.verdict == "sound", [f.message for f in result.findings]
    ids = {n.id for n in activity.nodes}
    assert {"s1", "s4", "s6", "s7"} <= ids  # each retried skill once (in its loop), the fallback's alternatives
    assert sum(n.kind is NodeKind.FORK for n in activity.nodes) == 1


def test_the_compiled_task_takes_the_retry_and_the_fallback_when_it_runs(library, tasks):
    combined = with_task(
        library, recipe_activities(check_recipe(tasks, library).raise_for_errors(), library, "assembly_tree")[0]
    )
    devices = Scripted([True, False, True])  # the second pick misses once
    result = execute(combined, "assembly_tree", devices=devices)
    assert result.status.value == "completed" and result.outputs["ok"] is True
    assert devices.grip_checks == 4  # pick 1, pick 2 twice (the retry), pick 3
    devices = Scripted([True, False, False, False])  # three misses: the retry is out of attempts
    failed = execute(combined, "assembly_tree", devices=devices)
    assert failed.status.value == "completed" and failed.outputs["ok"] is False and devices.grip_checks == 4


def test_parallel_branches_on_one_lane_are_a_lane_conflict_for_the_verifier(library, tasks):
    # recipe validate refuses this first; the verifier finds it on the compiled activity as well
    tasks["tree"]["sequence"][1] = {"parallel": {"branches": [{"skill": 2}, {"skill": 4}]}}
    tasks["tree"]["sequence"][2] = {"skill": 3}
    skills = tasks["skills"]
    for skill in skills:
        for value in skill["parameters"].values():
            if isinstance(value, dict) and "output_of" in value:
                value.pop("output_of")
        skill["parameters"] = {
            k: v.get("local", v) if isinstance(v, dict) and "local" in v else v for k, v in skill["parameters"].items()
        }
    tree = parse_tree(tasks["tree"], Findings("x"), {s["order"] for s in skills})
    activity = compile_tree(tree, skills, library, "conflict")
    result = verify_activity(with_task(library, activity), "conflict")
    conflicts = [f for f in result.findings if f.kind == "lane_conflict"]
    assert result.verdict == "unsound" and conflicts
    assert "lane robot" in conflicts[0].message and conflicts[0].trace


def test_recipe_compile_writes_a_task_that_simulate_and_verify_read(tmp_path):
    task = tmp_path / "assembly_tree.yaml"
    made = forked_cli.run(["recipe", "compile", str(TASKS_RECIPE), "--out", str(task)], cwd=ROOT)
    assert made.returncode == 0, made.stderr
    verified = forked_cli.run(
        ["verify", "activity_models", str(task), "--activity", "assembly_tree"],
        cwd=ROOT,
    )
    assert verified.returncode == 0 and "assembly_tree: sound" in verified.stdout, verified.stdout + verified.stderr
    gantt = tmp_path / "g.svg"
    simulated = forked_cli.run(
        [
            "simulate",
            "activity_models",
            str(task),
            "--activity",
            "assembly_tree",
            "--devices",
            "nominal",
            "--gantt",
            str(gantt),
        ],
        cwd=ROOT,
    )
    assert simulated.returncode == 0 and "output ok = true" in simulated.stdout, simulated.stderr
    assert gantt.read_text().startswith("<?xml")
