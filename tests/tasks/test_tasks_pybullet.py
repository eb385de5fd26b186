"""The shipped task-tree recipe in the pybullet cell, with both demo faults in one run: the second
pick misses once (the retry recovers) and block 3's localisation fails (the fallback re-localises
from another waiting pose); every part still ends within its tolerance."""

from __future__ import annotations

import json

import pytest
from tasks_paths import MODELS, ROOT, TASKS_RECIPE

import background
import forked_cli

pytestmark = pytest.mark.sim


CELL = str(MODELS / "cells" / "iiwa_cell.yaml")
RUNS = {
    "faults": [
        "run",
        str(TASKS_RECIPE),
        "--cell",
        CELL,
        "--json",
        "--fault",
        "4:grip_miss",
        "--fault",
        "6:localization_failure",
    ],
    "controller": ["run", str(TASKS_RECIPE), "--cell", CELL, "--via-controller", "--json"],
}


@background.job("task_tree_runs")
def _task_tree_runs(_folder):
    """Both runs, one after the other, in the background lane (tests/background.py)."""
    return {name: forked_cli.run(argv, cwd=ROOT, timeout=600) for name, argv in RUNS.items()}


@pytest.fixture(scope="module")
def task_tree_runs(tmp_path_factory):
    return background.result("task_tree_runs", tmp_path_factory)


def test_the_task_tree_recovers_from_a_grip_miss_and_a_failed_localisation_in_the_pybullet_cell(task_tree_runs):
    proc = task_tree_runs["faults"]
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(proc.stdout)
    attempts = [(s["order"], s["attempt"], s["status"], s.get("reason")) for s in report["skills"]]
    assert attempts == [
        (1, 1, "succeeded", None),
        (2, 1, "succeeded", None),
        (3, 1, "succeeded", None),
        (4, 1, "failed", "outcome"),
        (4, 2, "succeeded", None),
        (5, 1, "succeeded", None),
        (6, 1, "failed", "not_found"),
        (7, 1, "succeeded", None),
        (8, 1, "succeeded", None),
    ]
    parts = {p["id"]: p for p in report["parts"]}
    assert set(parts) == {"block_1", "block_2", "block_3"} and all(p["within_tolerance"] for p in parts.values())
    assert parts["block_3"]["placed_by"]["order"] == 8


def test_the_task_tree_runs_through_the_generated_controller_and_the_virtual_robot_controller(task_tree_runs):
    proc = task_tree_runs["controller"]
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(proc.stdout)
    assert report["route"] == "controller"
    assert [(s["order"], s["status"]) for s in report["skills"]] == [
        (1, "succeeded"),
        (2, "succeeded"),
        (3, "succeeded"),
        (4, "succeeded"),
        (5, "succeeded"),
        (6, "succeeded"),
        (8, "succeeded"),
        (7, "skipped"),
    ]
    assert all(p["within_tolerance"] for p in report["parts"]) and len(report["parts"]) == 3
