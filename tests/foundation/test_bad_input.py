"""Hostile and broken model files end in clear errors, never a hang or traceback."""

from __future__ import annotations

import subprocess
from pathlib import Path

import forked_cli
from actgen.library import Library


def run_validate(*paths: Path) -> subprocess.CompletedProcess:
    """``actgen validate`` in a process of its own (forked from this one, tests/forked_cli.py); a hang
    (60 s) fails the test. How fast a refusal is: the hostile-input goals of ``make bench``
    (benchmarks/bench_startup.py)."""
    return forked_cli.run(["validate", *paths], timeout=60)


def test_alias_bomb_is_refused_quickly(tmp_path: Path):
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]")
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    out = run_validate(bomb)
    assert out.returncode == 2
    assert f"{bomb}:1: YAML anchors and aliases are not allowed" in out.stdout
    assert "Traceback" not in out.stderr


def test_twenty_megabyte_file_gets_a_clear_error_in_seconds(tmp_path: Path):
    big = tmp_path / "big.yaml"
    chunk = "  - {activity: x, layer: primitive, doc: '" + "y" * 200 + "'}\n"
    big.write_text("activities:\n" + chunk * (20_000_000 // len(chunk)))
    out = run_validate(big)
    assert out.returncode == 2
    assert "YAML model files are limited to" in out.stdout and str(big) in out.stdout


def test_binary_garbage_is_not_utf8(tmp_path: Path):
    junk = tmp_path / "junk.yaml"
    junk.write_bytes(b"activity: x\n\xff\xfe\x00\x81garbage")
    library = Library.load(junk)
    assert [(d.code, d.location.line) for d in library.diagnostics] == [("encoding", 2)]


def test_deep_nesting_is_an_error_not_a_crash(tmp_path: Path):
    deep = tmp_path / "deep.yaml"
    deep.write_text("activity: " + "[" * 20000 + "]" * 20000 + "\n")
    out = run_validate(deep)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr and str(deep) in out.stdout


def test_python_tags_are_refused(tmp_path: Path):
    evil = tmp_path / "evil.yaml"
    evil.write_text("activity: !!python/object/apply:os.system ['echo pwned']\nlayer: primitive\n")
    library = Library.load(evil)
    assert library.diagnostics[0].code == "yaml-syntax"
    assert library.diagnostics[0].location.line == 1


def test_top_level_list_is_explained(tmp_path: Path):
    wrong = tmp_path / "list.yaml"
    wrong.write_text("- a\n- b\n")
    library = Library.load(wrong)
    assert library.diagnostics[0].code == "bad-value"
    assert "'activity:' or 'activities:'" in library.diagnostics[0].message


def test_hostile_names_and_docs_load_as_plain_data(tmp_path: Path):
    hostile = tmp_path / "hostile.yaml"
    hostile.write_text(
        'activity: "x\\nENDSWITCH; end # ! \\" \'"\n'
        "layer: primitive\n"
        'doc: "line one\\nEND\\n;DEFAULT"\n'
        "nodes:\n  - {id: start, kind: initial}\n  - {id: done, kind: final}\nflow: [start, done]\n"
    )
    library = Library.load(hostile)
    assert library.ok
    (activity,) = library.activities.values()
    assert "ENDSWITCH" in activity.name and "\n" in activity.doc


def test_missing_path_and_unknown_suffix(tmp_path: Path):
    other = tmp_path / "model.txt"
    other.write_text("activity: x\n")
    out = run_validate(tmp_path / "nope.yaml", other)
    assert out.returncode == 2
    assert "no such file or directory" in out.stdout
    assert "no loader for suffix '.txt'" in out.stdout
