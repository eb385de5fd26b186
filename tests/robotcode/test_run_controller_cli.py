"""``actgen run RECIPE --cell CELL --controller LANG [--generated DIR]``: bad programs and bad
combinations are refused with exit code 2 and a message naming the program's file and line."""

from __future__ import annotations

import subprocess
from pathlib import Path

import forked_cli

ROOT = Path(__file__).resolve().parents[2]
RECIPE = str(ROOT / "activity_models" / "recipes" / "assembly.json")
CELL = str(ROOT / "activity_models" / "cells" / "iiwa_cell.yaml")


def _actgen(*args: str) -> subprocess.CompletedProcess:
    return forked_cli.run(["run", RECIPE, *args], cwd=ROOT, timeout=120)


def test_a_misspelt_instruction_in_the_deployed_program_is_refused_with_its_line(tmp_path):
    folder = tmp_path / "generated"
    made = forked_cli.run(
        [
            "generate",
            str(ROOT / "activity_models"),
            "--target",
            "python",
            "--target",
            "rapid",
            "--cell",
            CELL,
            "--out",
            str(folder),
        ],
        cwd=ROOT,
        timeout=120,
    )
    assert made.returncode == 0, made.stderr
    program = folder / "rapid" / "actgen_selector.mod"
    lines = program.read_text().split("\n")
    number = next(i for i, line in enumerate(lines, start=1) if line.strip().startswith("MoveL "))
    lines[number - 1] = lines[number - 1].replace("MoveL ", "MovL ", 1)
    program.write_text("\n".join(lines))
    result = _actgen("--cell", CELL, "--controller", "rapid", "--generated", str(folder))
    assert result.returncode == 2
    assert f"actgen_selector.mod:{number}: unknown instruction or function 'MovL'" in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""


def test_the_controller_option_needs_a_cell_file():
    result = _actgen("--cell", "dry", "--controller", "krl")
    assert result.returncode == 2 and "needs --cell CELL.yaml" in result.stderr
