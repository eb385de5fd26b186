"""``recipe validate --cell`` refuses a PTP target the cell's arm cannot reach: the controller
interpolates a PTP in joint space (no line to sample) but refuses a target no posture within the
joint limits reaches, so the check asks for the target's posture (docs/recipe.md)."""

from __future__ import annotations

import json
from pathlib import Path

from actgen.cell import load_cell
from actgen.recipe import load_recipe

MODELS = Path(__file__).resolve().parents[2] / "activity_models"
KR6 = MODELS / "cells" / "kr6_cell.yaml"


def test_a_wait_pose_out_of_reach_is_an_error_at_its_line(library, tmp_path):
    document = json.loads((MODELS / "recipes" / "assembly.json").read_text())
    document["cell"] = "kr6_suction_cell"
    wait = document["skills"][0]["parameters"]["wait_pose"]
    wait["position"][0] = 1.6  # the KR 6 reaches about 0.9 m: a PTP no lin starts from
    recipe = tmp_path / "far_wait.json"
    recipe.write_text(json.dumps(document, indent=2))
    check = load_recipe(recipe, library, load_cell(KR6))
    assert not check.ok
    (found,) = [d for d in check.diagnostics if d.code == "unreachable-pose"]
    assert found.element == "$.skills[0].parameters.wait_pose" and found.location.file == str(recipe)
    line = recipe.read_text().splitlines()[found.location.line - 1]
    assert '"wait_pose"' in line, line
    assert "move_ptp of skill 1 (pick_localized, part block/block_1|assembly)" in found.message
    assert "has its target out of the reach of the arm of cell 'kr6_suction_cell'" in found.message
    assert "[1.600," in found.message and "sample point" not in found.message
    assert "move the part (or the pose) within the arm's reach" in found.message
