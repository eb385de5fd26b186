"""The shipped model library loads clean and has the paper's skills with real synchronisation."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from actgen.library import Library
from actgen.model import Layer, NodeKind
from one_process import run_here

MODELS = Path(__file__).resolve().parents[2] / "activity_models"
SKILLS = {"pick", "place", "localize_object", "scan", "pick_localized", "place_localized", "scan_localized"}
PRIMITIVES = {
    "move_ptp",
    "move_lin",
    "vacuum_on",
    "vacuum_off",
    "wait_input",
    "dwell",
    "capture_point_cloud",
    "estimate_pose",
    "follow_path",
}


def library() -> Library:
    return Library.load(MODELS)


def test_library_loads_without_diagnostics():
    lib = library()
    assert lib.diagnostics == []
    assert SKILLS <= {a.name for a in lib.by_layer(Layer.SKILL)}
    assert PRIMITIVES <= {a.name for a in lib.by_layer(Layer.PRIMITIVE)}
    assert lib.by_layer(Layer.TASK)


def test_primitives_are_device_operations_with_durations():
    lib = library()
    for name in PRIMITIVES:
        actions = [n for n in lib.get(name).nodes if n.kind is NodeKind.ACTION]
        assert actions and all(n.op and n.duration is not None for n in actions), name


def test_composites_synchronise_robot_and_vision_with_fork_and_join():
    lib = library()
    for name in ("pick_localized", "place_localized", "scan_localized"):
        activity = lib.get(name)
        kinds = {n.kind for n in activity.nodes}
        assert {NodeKind.FORK, NodeKind.JOIN} <= kinds, name
        fork = next(n for n in activity.nodes if n.kind is NodeKind.FORK)
        branch_lanes = {activity.node(e.target).lane for e in activity.outgoing(fork.id)}
        assert branch_lanes == {"robot", "vision"}, name
        # the estimated pose reaches the robot's skill by object flow, through the frame arithmetic
        assert any(e.source == "locate" and e.source_pin == "pose" for e in activity.edges)


def test_task_is_a_sequence_of_skills():
    lib = library()
    task = lib.get("assembly")
    called = [lib.callee(n) for n in task.calls()]
    assert len(called) >= 6 and all(c.layer is Layer.SKILL for c in called)
    assert {"pick_localized", "place"} <= {c.name for c in called}


def test_pick_checks_the_vacuum_before_departing():
    pick = library().get("pick")
    decision = next(n for n in pick.nodes if n.kind is NodeKind.DECISION)
    guards = {e.guard for e in pick.outgoing(decision.id)}
    assert guards == {"check.ok", "else"}


def test_cli_validate_summary_and_json():
    out = subprocess.run(
        [sys.executable, "-m", "actgen", "validate", str(MODELS)], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "7 skills" in out.stdout and "no problems found" in out.stdout
    out = run_here("validate", MODELS, "--json")  # the same command's JSON form, in this process
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    pick = next(a for a in report["activities"] if a["name"] == "pick")
    assert pick["layer"] == "skill" and pick["lanes"] == ["robot"] and pick["nodes"] == 10
    assert report["diagnostics"] == []
