"""recipe validate on task trees: the tree's shape, and the skills' pre/postconditions along
every path, each problem named by skill and JSON path."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

from tasks_paths import ROOT, TASKS_RECIPE

import forked_cli
from actgen.recipe import check_recipe
from actgen.recipe.source import Findings
from actgen.recipe.tree import parse_tree, tree_to_json


def errors(check):
    return [(d.code, d.element, d.message) for d in check.diagnostics if d.severity.value == "error"]


def test_the_shipped_task_recipe_is_valid_without_warnings(library, tasks):
    check = check_recipe(tasks, library)
    assert check.ok and check.diagnostics == []
    assert check.recipe.tree == tasks["tree"]


def test_the_tree_json_round_trips_through_the_parsed_nodes(library, tasks):
    tree = parse_tree(tasks["tree"], Findings("x"), {s["order"] for s in tasks["skills"]})
    assert tree_to_json(tree) == tasks["tree"]


def test_shape_errors_name_the_json_path(library, tasks):
    tasks["tree"]["sequence"][0] = {"retry": {"do": {"skill": 1}}}
    tasks["tree"]["sequence"][3] = {"loop": {"skill": 5}}
    tasks["tree"]["sequence"][5] = {"skill": 2}
    found = errors(check_recipe(tasks, library))
    assert ("missing-field", "$.tree.sequence[0].retry", "missing required field 'times'") in found
    assert any(c == "bad-tree-node" and e == "$.tree.sequence[3].loop" for c, e, _ in found)
    assert any(c == "duplicate-skill-node" and e == "$.tree.sequence[5].skill" for c, e, _ in found)


def test_a_tree_needs_format_2_and_format_2_needs_a_tree(library, tasks):
    v1 = copy.deepcopy(tasks) | {"format": "actgen-recipe/1"}
    assert any(e == "$.tree" for _, e, _ in errors(check_recipe(v1, library)))
    del tasks["tree"]
    assert any("needs 'tree'" in m for _, _, m in errors(check_recipe(tasks, library)))


def test_a_place_without_a_pick_is_an_error_naming_the_skill_and_its_path(library, tasks):
    tasks["tree"]["sequence"][0] = {"skill": 2}  # place block 1 first
    tasks["tree"]["sequence"][1] = {"sequence": [{"skill": 1}, {"skill": 3}]}
    found = errors(check_recipe(tasks, library))
    assert len(found) == 1
    code, element, message = found[0]
    assert code == "precondition" and element == "$.skills[1]"
    assert "skill 2 (place)" in message and "$.tree.sequence[0].skill" in message
    assert "holding(block/block_1|assembly)" in message


def test_a_linear_recipe_is_checked_as_its_sequence(library):
    data = json.loads((ROOT / "activity_models" / "recipes" / "assembly.json").read_text())
    data["skills"][0], data["skills"][1] = data["skills"][1], data["skills"][0]
    data["skills"][0]["order"], data["skills"][1]["order"] = 1, 2
    data["task"] = "not_a_library_task"
    found = errors(check_recipe(data, library))
    assert [c for c, _, _ in found] == ["precondition"] and "(place)" in found[0][2]


def test_picking_with_a_full_gripper_is_an_error(library, tasks):
    tasks["tree"]["sequence"][1] = {"skill": 3}  # block 1 is never placed before block 2 is picked
    tasks["tree"]["sequence"][5] = {"sequence": [{"skill": 8}, {"skill": 2}]}
    found = errors(check_recipe(tasks, library))
    assert any(c == "precondition" and "skill 4 (pick)" in m and "gripper empty" in m for c, _, m in found)


def test_a_retry_around_a_skill_that_can_never_succeed_is_an_error(library, tasks):
    tasks["tree"]["sequence"][0] = {"retry": {"times": 3, "do": {"skill": 2}}}
    tasks["tree"]["sequence"][1] = {"sequence": [{"skill": 1}, {"skill": 3}]}
    found = errors(check_recipe(tasks, library))
    assert ("retry-never-succeeds", "$.tree.sequence[0].retry") in [(c, e) for c, e, _ in found]


def test_parallel_branches_that_both_command_the_robot_are_refused(library, tasks):
    tasks["tree"]["sequence"][1] = {"parallel": {"branches": [{"skill": 2}, {"skill": 3}]}}
    tasks["tree"]["sequence"][2] = {
        "parallel": {"branches": [{"retry": {"times": 3, "do": {"skill": 4}}}, {"skill": 5}]}
    }
    del tasks["tree"]["sequence"][3]  # skill 5 moved into the block
    found = errors(check_recipe(tasks, library))
    conflicts = [(e, m) for c, e, m in found if c == "parallel-lane-conflict"]
    assert conflicts == [("$.tree.sequence[2].parallel", conflicts[0][1])]
    assert (
        "lane 'robot'" in conflicts[0][1]
        and "skill 4 (pick)" in conflicts[0][1]
        and "skill 5 (place)" in conflicts[0][1]
    )


def test_an_output_of_a_skill_that_may_not_have_run_is_reported(library, tasks):
    tasks["tree"]["sequence"][1] = {"parallel": {"success": "any", "branches": [{"skill": 2}, {"skill": 3}]}}
    check = check_recipe(tasks, library)
    assert check.ok  # it may hold: a warning, not an error
    assert {(d.code, d.element) for d in check.warnings} == {("precondition-maybe", "$.skills[3]")}
    messages = " ".join(d.message for d in check.warnings)
    assert "skill 3 succeeded" in messages and "gripper empty" in messages  # skill 2 (place) may not have run either
    tasks["tree"]["sequence"][1] = {"skill": 2}
    tasks["tree"]["sequence"].append({"skill": 3})
    found = errors(check_recipe(tasks, library))
    assert any(c == "precondition" and "skill 4 (pick)" in m and "skill 3 succeeded" in m for c, _, m in found)


def test_recipe_validate_cli_prints_the_problem_with_file_and_line(tmp_path, tasks):
    tasks["tree"]["sequence"][0] = {"retry": {"times": 3, "do": {"skill": 2}}}
    tasks["tree"]["sequence"][1] = {"sequence": [{"skill": 1}, {"skill": 3}]}
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(tasks, indent=2))
    proc = subprocess.run(
        [sys.executable, "-m", "actgen", "recipe", "validate", str(path), "--library", str(ROOT / "activity_models")],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 2, proc.stderr
    assert (
        f"{path}:" in proc.stderr
        and 'element "$.tree.sequence[0].retry"' in proc.stderr
        and "Traceback" not in proc.stderr
    )
    ok = forked_cli.run(["recipe", "validate", str(TASKS_RECIPE)], cwd=ROOT)  # the entry point ran above
    assert ok.returncode == 0 and "8 skill(s)" in ok.stdout
