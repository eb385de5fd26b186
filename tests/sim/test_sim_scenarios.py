"""The assembly recipe in the pybullet cell, end to end through ``actgen run`` (one process each:
forked from the test process, ``forked_cli``)."""

from __future__ import annotations

import json

import pytest
from sim_helpers import CELL, MODELS, ROOT

import forked_cli
from actgen.cell import load_cell

pytestmark = pytest.mark.sim
RECIPE = MODELS / "recipes" / "assembly.json"


def actgen_run(*extra: str) -> tuple[int, dict]:
    done = forked_cli.run(["run", RECIPE, "--cell", CELL, "--json", *extra], cwd=ROOT)
    assert done.stdout.strip(), done.stderr
    return done.returncode, json.loads(done.stdout)


@pytest.fixture(scope="module")
def demo_run(streamed):
    """One recorded demo run (seed 5, in process), shared by the tolerance and the determinism
    test (and the skill-line test): its report is the record's ``summary.json``."""
    run = streamed("in-process")
    return (run.returncode, run.summary), run.record


def test_demo_places_every_block_within_tolerance_without_touching_the_table(demo_run):
    (code, report), folder = demo_run
    assert code == 0, report
    assert [s["status"] for s in report["skills"]] == ["succeeded"] * 6
    assert [p["id"] for p in report["parts"]] == ["block_1", "block_2", "block_3"]
    for order, part in zip((2, 4, 6), report["parts"]):
        assert part["position_error_mm"] <= 2.0
        assert part["orientation_error_deg"] <= 2.0
        assert part["within_tolerance"] is True and part["placed_by"] == {"order": order, "type": "place"}
        assert part["tolerance"] == {"position_mm": 2.0, "orientation_deg": 2.0}  # the cell's
    assert report["status"] == "succeeded" and "failure" not in report
    assert report["table_contacts"] == 0
    assert report["sim_seconds"] > 20.0 and report["wall_seconds"] > 0.0
    starts = report["start_part_poses"]
    nominal = load_cell(CELL).part("block_1").start.position
    assert starts["block_1"]["position"][:2] != pytest.approx(nominal[:2], abs=1e-4)  # randomised start
    assert starts["block_1"]["position"][:2] == pytest.approx(nominal[:2], abs=0.021)  # within the jitter
    written = sorted(p.name for p in folder.iterdir())
    for name in (
        "gantt.svg",
        "cell_trace.json",
        "capture_1_rgb.png",
        "capture_1_depth.png",
        "end_scene_front.png",
        "summary.json",
    ):
        assert name in written
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "succeeded" and summary["parts"] == report["parts"]
    trace = json.loads((folder / "cell_trace.json").read_text())
    assert [s["status"] for s in trace["skills"]] == ["succeeded"] * 6
    assert sum(op["op"] == "move_lin" for op in trace["operations"]) == 12


def test_same_seed_gives_identical_results_and_another_seed_does_not(demo_run):
    first = demo_run[0][1]
    second = actgen_run("--seed", "5")[1]  # a fresh process, no recording
    other = actgen_run("--seed", "4")[1]
    assert first["final_part_poses"] == second["final_part_poses"]  # bit for bit (JSON floats round-trip)
    assert first["sim_seconds"] == second["sim_seconds"]
    assert first["start_part_poses"] != other["start_part_poses"]
    assert first["final_part_poses"] != other["final_part_poses"]


FAULT_RUN = """
from actgen.library import Library
from actgen.recipe import load_recipe
from actgen.runtime import run_recipe
from actgen.runtime.backends.pybullet import SimBackend
from actgen.sim.devices import Faults
library = Library.load([MODELS])
recipe = load_recipe(MODELS + "/recipes/assembly.json", library).raise_for_errors()
backend = SimBackend(CELL, seed=2, **KW)
report = run_recipe(recipe, library, backend)
records = backend.devices.records
failed = report.failure
index = max(i for i, r in enumerate(records) if r.path.startswith(FAILED_PREFIX)) if failed else None
emit({"skills": [(s.order, s.status.value, s.message) for s in report.skills],
      "ops": [(r.op, r.path, r.moved) for r in records], "stopped": backend.stopped,
      "summary": {k: v for k, v in backend.summary().items() if k in ("parts", "table_contacts")}})
backend.close()
"""


def test_a_part_taken_away_fails_the_vacuum_check_and_the_task_stops_without_motion(isolated):
    result = isolated(
        FAULT_RUN.replace("KW", "{'faults': Faults(taken_away=frozenset({'block_2'}))}").replace(
            "FAILED_PREFIX", "'pick_localized'"
        )
    )
    statuses = [s[1] for s in result["skills"]]
    assert statuses == ["succeeded", "succeeded", "failed", "skipped", "skipped", "skipped"]
    assert "ok = False" in result["skills"][2][2]
    assert result["stopped"] and "skill 3" in result["stopped"]
    ops = result["ops"]
    check = max(i for i, (op, path, _) in enumerate(ops) if op == "wait_input")
    assert ops[check][1].startswith("pick_localized/pick/wait_input")
    after = ops[check + 1 :]
    assert [op for op, _, _ in after] == ["vacuum_off"]  # release, and not a single motion
    assert not any(moved for _, _, moved in after)
    parts = {p["id"]: p for p in result["summary"]["parts"]}
    assert parts["block_1"]["position_error_mm"] < 2.0  # the first block is still in its slot


def test_a_part_missing_from_the_cell_stops_the_task_at_localisation(isolated):
    result = isolated(
        FAULT_RUN.replace("KW", "{'omit': frozenset({'block_3'})}").replace("FAILED_PREFIX", "'pick_localized'")
    )
    assert [s[1] for s in result["skills"]] == ["succeeded"] * 4 + ["failed", "skipped"]
    message = result["skills"][4][2]
    assert "frame" in message and "no value" in message  # the pose that localisation could not produce
    ops = result["ops"]
    estimates = [i for i, (op, _, _) in enumerate(ops) if op == "estimate_pose"]
    assert ops[estimates[-1]][0] == "estimate_pose"
    moves_after = [op for op, _, moved in ops[estimates[-1] + 1 :] if moved]
    assert moves_after == []  # no motion towards a part that is not there


def test_an_unreachable_place_is_refused_before_the_robot_moves(tmp_path):
    recipe = json.loads(RECIPE.read_text())
    place = next(s for s in recipe["skills"] if s["order"] == 2)
    place["parameters"]["approach"]["position"] = [1.6, 0.3, 0.3]  # beyond the arm's reach
    bad = tmp_path / "recipes" / "unreachable.json"
    bad.parent.mkdir()
    bad.write_text(json.dumps(recipe))
    done = forked_cli.run(
        [
            "run",
            str(bad),
            "--cell",
            str(CELL),
            "--library",
            str(MODELS),
            "--json",
            "--record",
            str(tmp_path / "rec"),
        ],
        cwd=ROOT,
    )
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)
    assert [s["status"] for s in report["skills"]] == ["succeeded", "failed"] + ["skipped"] * 4
    assert "unreachable" in report["skills"][1]["message"] and "before any motion" in report["skills"][1]["message"]
    trace = json.loads((tmp_path / "rec" / "cell_trace.json").read_text())
    place_ops = [op for op in trace["operations"] if op["path"].startswith("place/")]
    assert len(place_ops) == 1 and place_ops[0]["moved"] is False and "unreachable" in place_ops[0]["error"]
    assert trace["operations"][-1] is place_ops[0] or trace["operations"][-1] == place_ops[0]  # nothing after it


def test_the_six_axis_ur5e_cell_runs_the_same_recipe_through_its_urscript_controller():
    done = forked_cli.run(
        [
            "run",
            str(RECIPE),
            "--cell",
            str(MODELS / "cells" / "ur5e_cell.yaml"),
            "--library",
            str(MODELS),
            "--json",
            "--seed",
            "1",
            "--via-controller",
        ],
        cwd=ROOT,
    )
    report = json.loads(done.stdout)
    assert done.returncode == 0, report
    assert all(p["position_error_mm"] <= 2.0 and p["orientation_error_deg"] <= 2.0 for p in report["parts"])
    assert report["table_contacts"] == 0
    assert report["robot_connections"][0]["commands"] == 9  # over URScript's ascii frames (the cell's robot lane)


def test_the_scan_recipe_follows_its_tracked_path_in_the_cell(tmp_path):
    recipe = MODELS / "recipes" / "scan_tracked.json"
    done = forked_cli.run(["run", str(recipe), "--cell", str(CELL), "--json", "--record", str(tmp_path)], cwd=ROOT)
    report = json.loads(done.stdout)
    assert done.returncode == 0, report
    assert (
        report["parts"] == []
    )  # block_2 is only scanned; the blocks' targets are not this recipe's (was: 3 rows, 500+ mm)
    path_length = len(json.loads(recipe.read_text())["skills"][0]["parameters"]["path"])
    follow = [
        op for op in json.loads((tmp_path / "cell_trace.json").read_text())["operations"] if op["op"] == "follow_path"
    ]
    assert len(follow) == 1 and follow[0]["poses"] == path_length and follow[0]["moved"] is True
    assert follow[0]["duration"] > 0.5 and report["table_contacts"] == 0
