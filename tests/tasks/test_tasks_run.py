"""The task-tree executor on the dry cell: retries, fallbacks, parallel blocks, conditions and
for_each, with injected faults (``run --fault SKILL:KIND[:TIMES]``)."""

from __future__ import annotations

import json

import pytest
from tasks_paths import ROOT, TASKS_RECIPE

import forked_cli
from actgen.errors import InputError
from actgen.recipe import check_recipe
from actgen.runtime import open_backend
from actgen.runtime.faults import parse_fault
from actgen.runtime.tree_run import run_tree


def run(library, data, faults=(), stop=None):
    recipe = check_recipe(data, library).raise_for_errors()
    with open_backend("dry", recipe, library, {"stuck_inputs": {}}) as backend:
        if stop is not None:
            backend.safe_stop = stop.append
        report = run_tree(recipe, library, backend, faults=[parse_fault(f) for f in faults])
        log = list(backend.handler.log)
    return report, log


def rows(report):
    return [(s["order"], s["status"], s.get("reason"), s["attempt"]) for s in report.to_json()["skills"]]


def test_the_shipped_tree_runs_and_the_second_alternative_is_not_needed(library, tasks):
    report, _ = run(library, tasks)
    assert report.status == "succeeded"
    assert rows(report) == [
        (1, "succeeded", None, 1),
        (2, "succeeded", None, 1),
        (3, "succeeded", None, 1),
        (4, "succeeded", None, 1),
        (5, "succeeded", None, 1),
        (6, "succeeded", None, 1),
        (8, "succeeded", None, 1),
        (7, "skipped", None, 0),
    ]
    by_order = {s.order: s.seconds for s in report.skills}
    # the parallel block takes as long as its longer branch (place 2 on the robot, localise 3 on the camera)
    assert report.seconds == pytest.approx(sum(by_order.values()) - min(by_order[2], by_order[3]))
    assert report.summary() == "7/8 skill(s) succeeded (7 attempt(s), 0 failed)"


def test_a_grip_miss_is_retried_and_a_failed_localisation_falls_back(library, tasks):
    report, _ = run(library, tasks, ["4:grip_miss", "6:localization_failure"])
    assert report.status == "succeeded" and report.failure is None
    assert rows(report)[3:8] == [
        (4, "failed", "outcome", 1),
        (4, "succeeded", None, 2),
        (5, "succeeded", None, 1),
        (6, "failed", "not_found", 1),
        (7, "succeeded", None, 1),
    ]
    assert "ok = False" in report.skills[3].message
    assert report.skills[6].message.startswith("the localisation found no pose")


def test_a_retry_that_runs_out_of_attempts_fails_the_run_and_stops_safely(library, tasks):
    stops = []
    report, log = run(library, tasks, ["4:grip_miss:3"], stop=stops)
    assert report.status == "failed" and report.failure.order == 4
    assert [r[:2] for r in rows(report)] == [
        (1, "succeeded"),
        (2, "succeeded"),
        (3, "succeeded"),
        (4, "failed"),
        (4, "failed"),
        (4, "failed"),
        (5, "skipped"),
        (6, "skipped"),
        (7, "skipped"),
        (8, "skipped"),
    ]
    assert len(stops) == 1 and "skill 4 (pick)" in stops[0]


@pytest.mark.parametrize("kind, reason", [("device_error", "device_error"), ("timeout", "timeout")])
def test_device_errors_and_timeouts_fail_the_attempt_before_the_robot_moves(library, tasks, kind, reason):
    report, log = run(library, tasks, [f"1:{kind}"])
    assert rows(report)[:2] == [(1, "failed", reason, 1), (1, "succeeded", None, 2)]
    assert report.status == "succeeded"


def test_a_failed_precondition_fails_the_skill_before_any_motion(library, tasks):
    # if pick 1 misses, the fallback localises block 2 instead; the place after it then finds the gripper empty
    tasks["tree"] = {"sequence": [{"fallback": [{"skill": 1}, {"skill": 3}]}, {"skill": 2}]}
    check = check_recipe(tasks, library)
    assert check.ok and any(d.code == "precondition-maybe" for d in check.warnings)
    report, log = run(library, tasks, ["1:grip_miss"])
    assert report.status == "failed"
    place = report.skills[2]
    assert (place.order, place.status.value) == (2, "failed")
    assert place.message.startswith("precondition holding(block/block_1|assembly) does not hold")
    assert report.to_json()["skills"][2]["reason"] == "precondition"
    assert place.seconds == 0
    assert log and not [entry for entry in log if entry.path.startswith("place")]  # the place never reached a device


def test_for_each_runs_its_body_once_per_part(library, tasks):
    pick = next(s for s in tasks["skills"] if s["order"] == 1)
    place = next(s for s in tasks["skills"] if s["order"] == 2)
    tasks["skills"] = [pick, place]
    tasks["tree"] = {
        "for_each": {
            "parts": ["block/block_1|assembly", "block/block_2|assembly"],
            "do": {
                "sequence": [
                    {"skill": 1},
                    {"if": {"condition": {"output": {"order": 1, "output": "ok"}}, "then": {"skill": 2}}},
                ]
            },
        }
    }
    assert check_recipe(tasks, library).diagnostics == []
    report, log = run(library, tasks)
    assert report.status == "succeeded"
    assert [(s.order, s.part) for s in report.skills] == [
        (1, "block/block_1|assembly"),
        (2, "block/block_1|assembly"),
        (1, "block/block_2|assembly"),
        (2, "block/block_2|assembly"),
    ]
    estimates = [entry for entry in log if entry.op == "estimate_pose"]
    assert len(estimates) == 2


def test_if_takes_its_branch_from_an_earlier_outcome(library, tasks):
    tasks["tree"] = {
        "sequence": [
            {"fallback": [{"skill": 1}, {"skill": 3}]},
            {"if": {"condition": {"succeeded": 1}, "then": {"skill": 2}}},
        ]
    }
    assert check_recipe(tasks, library).ok
    report, _ = run(library, tasks)
    assert [(s.order, s.status.value) for s in report.skills][:2] == [(1, "succeeded"), (2, "succeeded")]
    report, _ = run(library, tasks, ["1:grip_miss"])
    assert report.status == "succeeded"
    assert [(s.order, s.status.value) for s in report.skills] == [
        (1, "failed"),
        (3, "succeeded"),
        (2, "skipped"),
        (4, "skipped"),
        (5, "skipped"),
        (6, "skipped"),
        (7, "skipped"),
        (8, "skipped"),
    ]


def test_fault_specs_are_checked():
    assert parse_fault("4:grip_miss:2").times == 2
    for bad in ("4", "x:grip_miss", "4:slip", "4:timeout:0"):
        with pytest.raises(InputError, match="--fault"):
            parse_fault(bad)


def test_run_cli_with_faults_reports_attempts_and_refuses_unknown_skills():
    base = ["run", str(TASKS_RECIPE), "--cell", "dry"]
    proc = forked_cli.run([*base, "--json", "--fault", "4:grip_miss"], cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    skills = json.loads(proc.stdout)["skills"]
    assert [(s["order"], s["attempt"], s["status"]) for s in skills][3:5] == [(4, 1, "failed"), (4, 2, "succeeded")]
    bad = forked_cli.run([*base, "--fault", "99:grip_miss"], cwd=ROOT)
    assert bad.returncode == 2 and "no skill with order 99" in bad.stderr and "Traceback" not in bad.stderr


def test_run_recipe_follows_the_tree_so_sweeps_and_opcua_do_too(library, tasks):
    from actgen.runtime import run_recipe

    recipe = check_recipe(tasks, library).raise_for_errors()
    with open_backend("dry", recipe, library, {"stuck_inputs": {}}) as backend:
        report = run_recipe(recipe, library, backend)
    assert report.status == "succeeded"
    assert [s.order for s in report.skills if s.status.value == "skipped"] == [
        7
    ]  # the fallback's alternative was not needed


def test_faults_are_refused_on_routes_whose_skills_run_elsewhere():
    cell = "activity_models/cells/iiwa_cell.yaml"
    command = [
        "run",
        str(TASKS_RECIPE),
        "--cell",
        cell,
        "--via-controller",
        "--fault",
        "4:grip_miss",
    ]
    proc = forked_cli.run(command, cwd=ROOT)
    assert proc.returncode == 2 and "--fault works with --cell dry or a cell file" in proc.stderr
    assert "Traceback" not in proc.stderr
