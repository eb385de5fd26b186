"""``recipe validate --cell``: a linear motion that crosses or grazes the arm's wrist singularity is
found before the run (the KR 6's first pick of the old layout, block_1 at x 0.40, crossed A5 = 0
at some start jitters and the KRL program stopped), with the recipe's JSON path and line, the
skill, the part, the A5 range and a hint; arms that are not 6-axis get no claim."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import forked_cli
from actgen.cell import load_cell
from actgen.recipe import check_recipe, load_recipe
from actgen.recipe.motion_trace import Motion, skill_motions

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
RECIPES = ("assembly.json", "assembly_tasks.json", "scan_tracked.json")
SIX_AXIS = ("kr6_cell.yaml", "irb1200_cell.yaml", "ur5e_cell.yaml")


def cell_with_block(tmp_path: Path, cell: str, block: str, x: float, y: float = -0.25) -> Path:
    """A copy of a shipped cell with one block's start moved to ``x, y`` (the rest as shipped); the
    old layout had block_1 at 0.40, -0.25."""
    text = (MODELS / "cells" / cell).read_text()
    line = next(row for row in text.splitlines() if f"id: {block}," in row)
    moved = re.sub(r"start: \{position: \[[^\]]*\]", f"start: {{position: [{x:.2f}, {y:.2f}, 0.015]", line)
    assert moved != line
    path = tmp_path / f"{block}_{x:.2f}_{cell}"
    path.write_text(text.replace(line, moved))
    return path


def wrist_findings(check) -> list:
    return [d for d in check.diagnostics if d.code.startswith("wrist-")]


def test_the_motions_of_a_localised_pick_are_traced_to_its_parameters(library):
    found = skill_motions(library, library.activities["pick_localized"])
    assert found == [
        Motion("ptp", "move_ptp", "wait_pose", False),
        Motion("ptp", "move_ptp", "approach", True),  # through pose_in_frame: in the part's frame
        Motion("lin", "move_lin", "grip", True),
        Motion("lin", "move_lin", "depart", True),
    ]
    scan = skill_motions(library, library.activities["scan"])
    assert [(m.kind, m.parameter, m.framed) for m in scan] == [
        ("ptp", "approach", False),
        ("path", "path", False),
        ("lin", "depart", False),
    ]


@pytest.mark.parametrize("cell", SIX_AXIS)
@pytest.mark.parametrize("recipe", RECIPES)
def test_the_shipped_recipes_keep_clear_of_the_wrist_singularity_on_every_shipped_arm(library, cell, recipe):
    check = load_recipe(MODELS / "recipes" / recipe, library, load_cell(MODELS / "cells" / cell))
    assert check.ok and wrist_findings(check) == [], [d.message for d in check.diagnostics]


def test_the_old_layout_is_refused_on_the_kr6_with_path_line_part_and_hint(library, tmp_path):
    old = load_cell(cell_with_block(tmp_path, "kr6_cell.yaml", "block_1", 0.40))
    check = load_recipe(MODELS / "recipes" / "assembly.json", library, old)
    assert not check.ok
    found = wrist_findings(check)
    assert {d.element for d in found} == {"$.skills[0].parameters.grip", "$.skills[0].parameters.depart"}
    grip = next(d for d in found if d.element.endswith("grip"))
    assert grip.code == "wrist-singularity" and grip.location.line is not None
    assert "move_lin of skill 1 (pick_localized, part block/block_1|assembly)" in grip.message
    low = float(grip.message.split("comes within ", 1)[1].split(" deg", 1)[0])
    assert low < 5.0 and "jitter extremes +-20 mm +-25 deg" in grip.message
    assert "move the part farther from the base, lower the robot, or use an angled tool" in grip.message


def test_a_pick_at_an_earlier_skills_found_pose_is_checked_at_that_parts_start(library, tmp_path):
    """assembly_tasks.json picks block 2 at the pose skill 3 localised (``output_of`` with ``local``)."""
    old = load_cell(cell_with_block(tmp_path, "kr6_cell.yaml", "block_2", 0.40))
    check = load_recipe(MODELS / "recipes" / "assembly_tasks.json", library, old)
    elements = {d.element for d in wrist_findings(check) if d.code == "wrist-singularity"}
    assert elements == {"$.skills[3].parameters.grip", "$.skills[3].parameters.depart"}


def test_a_small_margin_is_a_warning_and_the_iiwa_gets_no_claim(library, tmp_path):
    close = load_cell(cell_with_block(tmp_path, "kr6_cell.yaml", "block_1", 0.47))
    check = load_recipe(MODELS / "recipes" / "assembly.json", library, close)
    assert check.ok and {d.code for d in wrist_findings(check)} == {"wrist-margin"}
    iiwa = load_cell(cell_with_block(tmp_path, "iiwa_cell.yaml", "block_1", 0.40))
    assert wrist_findings(load_recipe(MODELS / "recipes" / "assembly.json", library, iiwa)) == []


def test_a_world_pose_line_is_checked_without_a_cell_part(library, assembly):
    """A place's lines are world poses: moved close to the KR 6's base, the descent is found."""
    place = assembly["skills"][1]["parameters"]
    for key, z in (("approach", 0.14), ("place", 0.06), ("depart", 0.16)):
        place[key]["position"] = [0.40, -0.25, z]
    check = check_recipe(assembly, library, cell=load_cell(MODELS / "cells" / "kr6_cell.yaml"))
    assert "$.skills[1].parameters.place" in {d.element for d in wrist_findings(check)}
    without = check_recipe(assembly, library)  # no cell: no motion check
    assert without.ok and wrist_findings(without) == []


def test_the_cli_exits_2_naming_file_and_line_and_notes_an_unchecked_arm(library, tmp_path):
    recipe = MODELS / "recipes" / "assembly.json"
    old = cell_with_block(tmp_path, "kr6_cell.yaml", "block_1", 0.40)
    line = next(d.location.line for d in load_recipe(recipe, library, load_cell(old)).diagnostics)
    cli = ["recipe", "validate", str(recipe)]
    done = forked_cli.run([*cli, "--cell", str(old)], cwd=ROOT)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert f'{recipe}:{line}: element "$.skills[0].parameters.grip": move_lin' in done.stderr, done.stderr
    report = forked_cli.run([*cli, "--cell", str(old), "--json"], cwd=ROOT)
    assert {d["code"] for d in json.loads(report.stdout)["diagnostics"]} == {"wrist-singularity", "nominal-pose"}
    iiwa = forked_cli.run([*cli, "--cell", str(MODELS / "cells" / "iiwa_cell.yaml")], cwd=ROOT)
    assert iiwa.returncode == 0 and "not a 6-axis arm, linear motions not checked" in iiwa.stdout
