"""The note ``generate`` prints for a primitive that robot cases inline names a few callers, not all."""

from __future__ import annotations

from codegen_paths import CELL, MODELS

from actgen.cli import main


def _skills(count: int) -> str:
    """``count`` robot skills, each waiting for the vacuum through the ``wait_input`` primitive."""
    return "activities:\n" + "".join(
        f"  - activity: wait_{i:02d}\n    layer: skill\n    lanes: [robot]\n    nodes:\n"
        "      - {id: s, kind: initial, lane: robot}\n"
        "      - {id: w, kind: call, lane: robot, behavior: wait_input, args: {input: vacuum_ok}}\n"
        "      - {id: e, kind: final, lane: robot}\n    flow: [s, w, e]\n"
        for i in range(count)
    )


def _note(tmp_path, capsys, count: int) -> str:
    skills = tmp_path / "skills.yaml"
    skills.write_text(_skills(count))
    argv = ["generate", str(MODELS / "primitives"), str(skills), "--target", "krl", "--cell", str(CELL)]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if "wait_input: no selector case" in line]
    assert len(lines) == 1, lines
    return lines[0]


def test_the_note_names_the_first_callers_and_counts_the_rest(tmp_path, capsys):
    note = _note(tmp_path, capsys, 40)
    assert note.endswith("call it: wait_00, wait_01, wait_02, wait_03, wait_04 and 35 more")
    assert "wait_05" not in note and len(note) < 300


def test_a_few_callers_are_all_named(tmp_path, capsys):
    assert _note(tmp_path, capsys, 5).endswith("call it: wait_00, wait_01, wait_02, wait_03, wait_04")
