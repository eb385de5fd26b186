"""Inputs are bounded before they are read: a FIFO never blocks, /dev/zero and a 20 GB sparse file
never reach memory, a directory that cannot be listed is an error. Every command says which
path and why, exits 2, and has no traceback (the tests give each command a hard timeout)."""

from __future__ import annotations

import errno
import os

import pytest
from hostile_helpers import CELL, MODELS, RECIPE, STEP, actgen, assert_bad_input, cli

from actgen.cad.prescan import MAX_NESTING, prescan_step
from actgen.errors import InputError
from actgen.library import Library, model_files
from actgen.loaders.limited import InputLimitError, read_limited


@pytest.fixture()
def hostile(tmp_path):
    """A FIFO, a /dev/zero symlink and a 20 GB sparse file, under several suffixes."""
    files = {}
    for suffix in ("yaml", "json", "step"):
        fifo = tmp_path / f"fifo.{suffix}"
        os.mkfifo(fifo)
        zero = tmp_path / f"zero.{suffix}"
        zero.symlink_to("/dev/zero")
        sparse = tmp_path / f"sparse.{suffix}"
        with sparse.open("wb") as handle:
            handle.truncate(20 * 1024**3)
        files[suffix] = {"fifo": fifo, "zero": zero, "sparse": sparse}
    return files


def test_read_limited_refuses_what_is_not_a_small_regular_file(hostile, tmp_path):
    for kind, path in hostile["yaml"].items():
        with pytest.raises(InputLimitError) as caught:
            read_limited(path, 1024)
        assert caught.value.errno == (errno.EFBIG if kind == "sparse" else errno.EINVAL), kind
    with pytest.raises(InputLimitError, match="is a directory"):
        read_limited(tmp_path, 1024)
    small = tmp_path / "small.txt"
    small.write_bytes(b"x" * 1024)
    assert read_limited(small, 1024) == b"x" * 1024
    with pytest.raises(InputLimitError, match="limit"):
        read_limited(small, 1023)


@pytest.mark.parametrize("kind", ["fifo", "zero", "sparse"])
def test_model_commands_refuse_fifos_devices_and_huge_files(hostile, kind):
    path = hostile["yaml"][kind]
    for command in (["validate", path], ["verify", path], ["diagram", path, "--all", "--out", path.parent / "d"]):
        done = cli(*command)
        assert_bad_input(done, str(path))
        assert "no model files" not in done.stderr  # an empty result is not success


@pytest.mark.parametrize("kind", ["fifo", "zero", "sparse"])
def test_recipe_run_and_simulate_refuse_them_too(hostile, kind):
    recipe = hostile["json"][kind]
    assert_bad_input(cli("recipe", "validate", recipe, "--library", MODELS), str(recipe))
    cell = hostile["yaml"][kind]
    assert_bad_input(cli("run", RECIPE, "--cell", cell), str(cell))
    assert_bad_input(cli("simulate", MODELS, "--activity", "pick", "--inputs", cell), str(cell))


@pytest.mark.parametrize("kind", ["fifo", "zero", "sparse"])
def test_step_files_that_are_fifos_or_devices_are_refused_before_opencascade(hostile, kind):
    with pytest.raises(InputError, match="cannot read STEP file"):
        prescan_step(hostile["step"][kind])


def test_an_unlistable_directory_is_an_error_not_no_model_files(tmp_path, monkeypatch):
    """(The suite may run as root, which reads any directory: the failure is injected.)"""
    locked = tmp_path / "locked"
    locked.mkdir()
    real_scandir = os.scandir

    def scandir(path="."):
        if os.fspath(path) == str(locked):
            raise PermissionError(errno.EACCES, "Permission denied", str(locked))
        return real_scandir(path)

    monkeypatch.setattr(os, "scandir", scandir)
    problems: list[OSError] = []
    assert model_files(locked, problems) == [] and problems
    library = Library.load([locked])
    [diagnostic] = library.diagnostics
    assert (
        diagnostic.code == "unreadable"
        and "Permission denied" in diagnostic.message
        and diagnostic.severity.value == "error"
    )


def test_the_shipped_step_file_passes_the_prescan():
    assert prescan_step(STEP).startswith(b"ISO-10303-21")


def _step_with(tmp_path, line: str):
    text = STEP.read_text(encoding="utf-8")
    at = text.index("DATA;") + len("DATA;\n")
    path = tmp_path / "hostile.step"
    path.write_text(text[:at] + line + "\n" + text[at:])
    return path, text[:at].count("\n") + 1


def test_deep_nesting_and_huge_numbers_in_step_are_refused_with_their_line(tmp_path):
    deep, line = _step_with(tmp_path, "#999999=CARTESIAN_POINT(''," + "(" * 70_000 + "0." + ")" * 70_000 + ");")
    with pytest.raises(InputError, match=rf"hostile.step:{line}: parentheses nested deeper than {MAX_NESTING}"):
        prescan_step(deep)
    for number in ("1.E308", "-1.5E+400", "12345678901234567.0"):
        huge, line = _step_with(tmp_path, f"#999999=CARTESIAN_POINT('',({number},0.,0.));")
        with pytest.raises(InputError, match=rf"hostile.step:{line}: number .* is out of range"):
            prescan_step(huge)
    quoted, _ = _step_with(tmp_path, "#999999=PRODUCT('" + "(" * 100 + "','',' 1.E308 ',());")  # text, not structure
    assert prescan_step(quoted)


@pytest.mark.cad
def test_every_cad_command_refuses_70000_nested_parentheses_without_crashing(tmp_path):
    deep, line = _step_with(tmp_path, "#999999=CARTESIAN_POINT(''," + "(" * 70_000 + "0." + ")" * 70_000 + ");")
    out = tmp_path / "out"
    commands = [
        ["cad", "parts", deep],
        ["cad", "skills", deep],
        ["cad", "view", deep, "--out", out / "v.png"],
        ["cad", "annotate", deep, "--task", MODELS / "tasks" / "assembly.yaml", "--out", out / "a.step"],
        [
            "recipe",
            "make",
            "--step",
            deep,
            "--session",
            MODELS / "cad" / "assembly.session.yaml",
            "--out",
            out / "r.json",
        ],
    ]
    assert_bad_input(actgen(*commands[0], timeout=120), f"{deep}:{line}", "nested deeper")  # a process: exit 2, not 139
    for command in commands[1:]:
        assert_bad_input(cli(*command, seconds=60), f"{deep}:{line}", "nested deeper")
    assert not out.exists()


def test_a_cell_service_mesh_or_cell_reference_to_a_fifo_is_refused(hostile, tmp_path):
    cell = tmp_path / "cell.yaml"
    cell.write_text(CELL.read_text().replace("urdf: kuka_iiwa/model.urdf", f"urdf: {hostile['yaml']['fifo']}"))
    done = actgen("run", RECIPE, "--cell", cell, timeout=60)  # pybullet in its own process
    assert_bad_input(done, "cannot read robot URDF")


@pytest.mark.parametrize("kind", ["fifo", "zero", "sparse"])
def test_a_session_whose_cell_or_mesh_is_a_fifo_device_or_huge_file_is_refused(hostile, tmp_path, kind):
    session = (MODELS / "sessions" / "assembly.yaml").read_text()
    bad_cell = tmp_path / "cell_session.yaml"
    bad_cell.write_text(session.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {hostile['yaml'][kind]}"))
    assert_bad_input(cli("recipe", "make", bad_cell, "--out", tmp_path / "r1.json"), str(hostile["yaml"][kind]))
    mesh = hostile["yaml"][kind].with_suffix(".obj")
    mesh.symlink_to(hostile["yaml"][kind])
    bad_mesh = tmp_path / "mesh_session.yaml"
    text = session.replace("cell: ../cells/iiwa_cell.yaml", f"cell: {CELL}")
    at = text.index("    block:")  # under geometry: parts:
    bad_mesh.write_text(text[:at] + f"    block:\n      mesh: {mesh}\n" + _after_vertices(text[at:]))
    done = cli("recipe", "make", bad_mesh, "--out", tmp_path / "r2.json")
    assert_bad_input(done, str(mesh))
    assert not (tmp_path / "r1.json").exists() and not (tmp_path / "r2.json").exists()


def _after_vertices(block: str) -> str:
    """The session text after the inline ``block`` part (its geometry replaced by a mesh)."""
    lines = block.splitlines(keepends=True)[1:]
    rest = [i for i, line in enumerate(lines) if line.strip() and not line.startswith("      ")]
    return "".join(lines[rest[0] :]) if rest else ""
