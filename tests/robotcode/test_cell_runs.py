"""The demo recipe through each generated robot program in its interpreter, in the pybullet cell,
against the virtual controller's run of the same recipe (``session.compare_controllers``): same
skills and statuses, the same motions and gripper operations in the same order, parts placed
within 1 mm of their targets and of the virtual controller's placement errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import background
from actgen.library import Library
from actgen.recipe import load_recipe
from actgen.runtime.backends.robotprogram import compare_controllers

ROOT = Path(__file__).resolve().parents[2]
MODELS = str(ROOT / "activity_models")
CELL = str(ROOT / "activity_models" / "cells" / "iiwa_cell.yaml")
RECIPE = ROOT / "activity_models" / "recipes" / "assembly.json"

pytestmark = pytest.mark.sim


@background.job("controller_rows")
def _controller_rows(_folder: Path) -> dict[str, dict]:
    """The four runs, unrecorded: each row carries its run's final part poses (pictures cost ~1 s a
    run); in the background lane (tests/background.py)."""
    library = Library.load([MODELS])
    recipe = load_recipe(str(RECIPE), library).raise_for_errors()
    return {row["controller"]: row for row in compare_controllers(recipe, library, CELL, [MODELS], seed=0)}


@pytest.fixture(scope="module")
def controller_rows(tmp_path_factory) -> dict[str, dict]:
    return background.result("controller_rows", tmp_path_factory)


@pytest.fixture(scope="module")
def rows(controller_rows) -> dict[str, dict]:
    return controller_rows


def test_the_virtual_controller_reference_succeeds(rows):
    assert list(rows) == ["virtual", "krl", "urscript", "rapid"]
    assert rows["virtual"]["status"] == "succeeded" and len(rows["virtual"]["skills"]) == 6


@pytest.mark.parametrize("language", ["krl", "urscript", "rapid"])
def test_demo_recipe_through_the_generated_program_matches_the_virtual_controller(rows, language):
    reference, mine = rows["virtual"], rows[language]
    assert mine["status"] == "succeeded", mine
    assert mine["skills"] == reference["skills"]
    assert mine["device_ops"] == reference["device_ops"] and len(mine["device_ops"]) > 20
    for part, theirs in zip(mine["parts"], reference["parts"], strict=True):
        assert part["id"] == theirs["id"]
        assert part["position_error_mm"] < 1.0 and abs(part["position_error_mm"] - theirs["position_error_mm"]) < 1.0
    assert mine["sim_seconds"] == pytest.approx(reference["sim_seconds"], rel=0.01)
    poses, reference_poses = mine["final_part_poses"], reference["final_part_poses"]
    assert set(poses) == set(reference_poses) and len(poses) == 4
    for part, pose in poses.items():  # every part ends within 1 mm of where the virtual controller put it
        assert math.dist(pose["position"], reference_poses[part]["position"]) < 1e-3
    [session] = mine["robot_connections"]
    assert session["language"] == language and session["ended"] == "stopped by the PC"
    assert session["motions"] == sum(1 for _, moved in reference["device_ops"] if moved)
