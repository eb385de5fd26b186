"""What the cell would refuse is refused before anything moves, by the earliest command.

``actgen run`` checks the recipe in the cell of its route with the same function as ``recipe
validate --cell`` (the wrist singularity, sample points out of the arm's reach, a nominal pose
far from the part's start), on every route: the cell file, the recipe's own cell for ``dry`` and
``tcp://``. The motion check's findings are cached (recipe + cell + models + code), so a second
run pays neither the sampling nor the scipy import.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import forked_cli
from actgen.cell import load_cell
from actgen.recipe import check_recipe, load_recipe
from actgen.recipe.nominal_check import tolerance

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
ASSEMBLY = MODELS / "recipes" / "assembly.json"
KR6 = MODELS / "cells" / "kr6_cell.yaml"
# the command in a fresh interpreter; prints its exit code and the top-level modules it imported
PROBE = (
    "import sys, json\nfrom actgen.cli import main\ncode = main(sys.argv[1:])\n"
    "print('MODULES ' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})), file=sys.stderr)\n"
    "sys.exit(code)\n"
)


def _env(cache: Path | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("ACTGEN_CACHE")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    env.update({"ACTGEN_CACHE_DIR": str(cache)} if cache else {"ACTGEN_CACHE": "off"})
    return env


def answer(*args: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of a command whose imports are not asserted and that uses no
    cache: a forked child of this process (tests/forked_cli.py), environment as ``actgen``'s below."""
    done = forked_cli.run(args, cwd=ROOT, env=_env(None), timeout=300)
    return done.returncode, done.stdout, done.stderr


def actgen(*args: str, cache: Path | None = None) -> tuple[int, str, str, set[str]]:
    """(exit code, stdout, stderr without the probe's line, imported top-level modules), in a
    fresh interpreter: what a command imports is what these tests assert."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *args], capture_output=True, text=True, env=_env(cache), cwd=ROOT, timeout=300
    )
    lines = done.stderr.splitlines()
    marker = [line for line in lines if line.startswith("MODULES ")]
    assert marker, done.stderr[-2000:]
    stderr = "\n".join(line for line in lines if not line.startswith("MODULES "))
    return done.returncode, done.stdout, stderr, set(json.loads(marker[-1].removeprefix("MODULES ")))


def kr6_recipe(tmp_path: Path, name: str = "recipe.json", place_x: float | None = None, shift: float = 0.0) -> Path:
    """The shipped assembly recipe written for the KR 6 cell; with ``place_x`` its first place
    (approach, place, depart) moved out to that x; with ``shift`` block_1's nominal pose moved in y."""
    document = json.loads(ASSEMBLY.read_text())
    document["cell"] = "kr6_suction_cell"
    if place_x is not None:
        for key in ("approach", "place", "depart"):
            document["skills"][1]["parameters"][key]["position"][0] = place_x
    document["skills"][0]["parameters"]["features"]["nominal_pose"]["position"][1] += shift
    path = tmp_path / name
    path.write_text(json.dumps(document, indent=2))
    return path


def old_layout(tmp_path: Path) -> Path:
    """The KR 6 cell with block_1 where the old layout had it (x 0.40, y -0.25: a pick through A5 = 0)."""
    text = KR6.read_text()
    moved = text.replace("start: {position: [0.62, -0.03, 0.015]}", "start: {position: [0.40, -0.25, 0.015]}", 1)
    assert moved != text
    path = tmp_path / "old_kr6_cell.yaml"
    path.write_text(moved)
    return path


def warnings(text: str) -> list[str]:
    return [line for line in text.splitlines() if ": warning: " in line]


def error_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith(str(ASSEMBLY)) and ": warning:" not in line]


def test_a_run_in_the_cell_refuses_what_recipe_validate_refuses_before_anything_moves(tmp_path):
    cell = str(old_layout(tmp_path))
    code, _, validated = answer("recipe", "validate", str(ASSEMBLY), "--cell", cell)
    assert code == 2 and error_lines(validated)
    code, out, refused, modules = actgen("run", str(ASSEMBLY), "--cell", cell)
    assert code == 2 and "Traceback" not in refused and out == ""
    assert error_lines(refused) == error_lines(validated)  # one check, the same messages
    assert 'element "$.skills[0].parameters.grip": move_lin of skill 1' in refused
    assert "pybullet" not in modules  # refused before the cell was built


def test_a_dry_run_checks_the_recipes_own_cell_and_a_place_out_of_reach_is_refused(tmp_path):
    recipe = kr6_recipe(tmp_path, place_x=1.2)
    code, out, err = answer("run", str(recipe), "--cell", "dry", "--library", str(MODELS))
    assert code == 2 and out == "" and "Traceback" not in err
    assert f"{recipe}:" in err and 'element "$.skills[1].parameters.place": move_lin of skill 2 (place' in err
    assert "leaves the reach of the arm of cell 'kr6_suction_cell'" in err and "or move the robot base" in err


def test_a_tcp_run_is_refused_before_it_listens_for_the_robot(tmp_path):
    recipe = kr6_recipe(tmp_path, place_x=1.2)
    code, _, err = answer("run", str(recipe), "--cell", "tcp://127.0.0.1:0", "--library", str(MODELS))
    assert code == 2 and "leaves the reach" in err and "listening on" not in err


def test_warnings_are_printed_once_and_a_second_run_takes_the_motion_check_from_the_cache(tmp_path):
    recipe = kr6_recipe(tmp_path, shift=0.05)  # block_1 expected 50 mm off its start: a warning
    cache = tmp_path / "cache"
    first = actgen("run", str(recipe), "--cell", "dry", "--library", str(MODELS), cache=cache)
    assert first[0] == 0, first[2]
    assert first[1].count("nominal_pose of part block/block_1|assembly") == 1
    assert "scipy" in first[3]  # the motions were sampled on the KR 6
    second = actgen("run", str(recipe), "--cell", "dry", "--library", str(MODELS), cache=cache)
    assert second[0] == 0 and warnings(second[1]) == warnings(first[1]) and len(warnings(first[1])) == 1
    assert "scipy" not in second[3]  # the same findings, from the cache
    assert list((cache / "cellcheck").glob("*.json"))
    moved = kr6_recipe(tmp_path, name="moved.json", place_x=1.2)  # other content: checked afresh
    third = actgen("run", str(moved), "--cell", "dry", "--library", str(MODELS), cache=cache)
    assert third[0] == 2 and "leaves the reach" in third[2] and "scipy" in third[3]


def test_a_damaged_cache_entry_is_ignored(tmp_path):
    recipe = kr6_recipe(tmp_path, place_x=1.2)
    cache = tmp_path / "cache"
    # a fresh interpreter: the cache is used only while the checker is not imported (this process has it)
    first = actgen("recipe", "validate", str(recipe), "--cell", str(KR6), "--json", cache=cache)
    entries = list((cache / "cellcheck").glob("*.json"))
    assert first[0] == 2 and entries
    for entry in entries:
        data = json.loads(entry.read_text())
        data["findings"] = [[["skills"], "x", "planted", "fatal"]]
        entry.write_text(json.dumps(data))
    again = actgen("recipe", "validate", str(recipe), "--cell", str(KR6), "--json", cache=cache)
    assert again[:2] == first[:2] and "planted" not in again[1]


def test_a_place_out_of_reach_names_path_line_skill_part_point_and_hint(library, tmp_path):
    recipe = kr6_recipe(tmp_path, place_x=1.2)
    check = load_recipe(recipe, library, load_cell(KR6))
    assert not check.ok
    found = [d for d in check.diagnostics if d.code == "unreachable-pose"]
    assert {d.element for d in found} == {f"$.skills[1].parameters.{key}" for key in ("approach", "place", "depart")}
    place = next(d for d in found if d.element.endswith("place"))
    assert place.location.line is not None and place.location.file == str(recipe)
    assert "move_lin of skill 2 (place, part block/block_1|assembly)" in place.message
    assert (
        "leaves the reach of the arm of cell 'kr6_suction_cell' (no posture within its joint limits)" in place.message
    )
    assert "at TCP [1.200, 0.250, 0.060] m, quaternion [0, 1, 0, 0] (robot base frame; 0 sample" in place.message
    assert "move the part (or the pose) within the arm's reach, or move the robot base" in place.message
    assert check_recipe(json.loads(recipe.read_text()), library).ok  # no cell: no arm to reach with


def test_a_pick_of_a_part_laid_out_beyond_the_arm_is_refused_at_its_start(library, tmp_path):
    text = KR6.read_text().replace("start: {position: [0.62, -0.03, 0.015]}", "start: {position: [1.05, -0.03, 0.015]}")
    cell = tmp_path / "far.yaml"
    cell.write_text(text)
    check = load_recipe(ASSEMBLY, library, load_cell(cell))
    found = {d.element: d for d in check.diagnostics if d.code == "unreachable-pose"}
    approach, grip = found["$.skills[0].parameters.approach"], found["$.skills[0].parameters.grip"]  # a PTP, a line
    assert "move_ptp of skill 1" in approach.message and "has its target out of the reach" in approach.message
    assert "(robot base frame, the part at its start in the cell; 0 sample point(s) before it reached)" in grip.message


def test_a_nominal_pose_far_from_the_parts_start_is_warned_with_both_poses(library, tmp_path):
    cell = load_cell(KR6)
    limit_m, limit_deg = tolerance(cell.part("block_1"), cell)
    assert (round(limit_m * 1000, 1), limit_deg) == (30.3, 27.0)  # sqrt(2) x 20 mm jitter + 2 mm; 25 + 2 deg
    check = load_recipe(kr6_recipe(tmp_path, shift=0.05), library, load_cell(MODELS / "cells" / "iiwa_cell.yaml"))
    assert check.ok  # a warning: the run may go on
    (warned,) = [d for d in check.diagnostics if d.code == "nominal-pose"]
    assert warned.element == "$.skills[0].parameters.features.nominal_pose" and warned.location.line is not None
    assert "position [0.620, 0.020, 0.015] m" in warned.message  # the recipe's
    assert "position [0.620, -0.030, 0.015] m" in warned.message  # the cell's start
    assert "is 50.0 mm and 0.0 deg from its start in cell 'iiwa_suction_cell'" in warned.message
    assert (
        "allow 30.3 mm and 27.0 deg" in warned.message
        and "write the part's cell start as its nominal_pose" in warned.message
    )


def test_a_nominal_pose_within_the_jitter_or_half_turned_is_not_warned(library, assembly):
    cell = load_cell(MODELS / "cells" / "iiwa_cell.yaml")
    nominal = assembly["skills"][0]["parameters"]["features"]["nominal_pose"]
    nominal["position"][0] += 0.02  # inside the jitter box
    nominal["quaternion"] = [0.0, 0.0, 0.0, 1.0]  # a box half-turned about z is the same box
    assert [d for d in check_recipe(assembly, library, cell=cell).diagnostics if d.code == "nominal-pose"] == []
    nominal["quaternion"] = [0.7071068, 0.0, 0.0, 0.7071068]  # a quarter turn: the long side across
    (warned,) = [d for d in check_recipe(assembly, library, cell=cell).diagnostics if d.code == "nominal-pose"]
    assert "and 90.0 deg from its start" in warned.message


def far_bar_grip(tmp_path: Path) -> Path:
    """The shipped multi-robot models with the KR 6's bar grip moved 1.5 m out of its base."""
    folder = tmp_path / "multirobot"
    folder.mkdir()
    for source in (MODELS / "multirobot").glob("*.yaml"):
        (folder / source.name).write_text(source.read_text())
    task = folder / "two_robot_assembly.yaml"
    text = task.read_text()
    head, _, rest = text.partition("- name: bar_grip_grip\n")
    moved = rest.replace("    - 0.4\n    - 0.43\n    - 0.03\n", "    - 1.5\n    - 0.43\n    - 0.03\n", 1)
    assert moved != rest
    task.write_text(head + "- name: bar_grip_grip\n" + moved)
    return folder


def test_a_two_robot_run_checks_each_robots_lines_on_its_own_arm(tmp_path, capsys):
    from actgen.cli import main
    from actgen.library import Library
    from actgen.multicell import load_multi_cell
    from actgen.runtime.early import task_motion_findings

    cell = MODELS / "cells" / "two_robot_cell.yaml"
    shipped = Library.load([MODELS, MODELS / "multirobot"])
    assert task_motion_findings(shipped, "two_robot_assembly", load_multi_cell(cell)) == []
    folder = far_bar_grip(tmp_path)
    library = Library.load([MODELS / "primitives", MODELS / "skills", folder])
    found = task_motion_findings(library, "two_robot_assembly", load_multi_cell(cell))
    grip = next(d for d in found if d.code == "unreachable-pose")
    assert grip.element == "two_robot_assembly/pick_bar.grip"
    assert grip.location.file.endswith("two_robot_assembly.yaml") and grip.location.line is not None
    assert "move_lin of step pick_bar (pick) of robot kr6 leaves the reach of the arm of cell" in grip.message
    args = ["multirobot", "run", str(MODELS / "primitives"), str(MODELS / "skills"), str(folder)]
    assert main([*args, "--task", "two_robot_assembly", "--cell", str(cell)]) == 2  # before any world is built
    assert "pick_bar.grip" in capsys.readouterr().err
